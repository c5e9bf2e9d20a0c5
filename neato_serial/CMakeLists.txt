# The Botvac's USB serial console: the device, one command at a time, the replies' parsers.
roboclean_component(neato_serial DIR neato_serial
  USES base serial
  SOURCES
    console_reply.cpp
    console.cpp
    console_device.cpp
  LINKS fmt::fmt)
