# Byte streams to serial devices: the Transport port, ttys (termios raw) and Unix sockets.
roboclean_component(serial DIR serial_link
  USES base
  SOURCES
    fd_transport.cpp)
