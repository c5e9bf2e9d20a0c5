# Byte streams to serial devices: the Transport port, ttys (termios raw), Unix sockets,
# and the pseudo-terminals the device emulators serve on.
roboclean_component(serial DIR serial_link
  USES base
  SOURCES
    fd_transport.cpp
    pty.cpp)
