# The Botvac's USB serial console: the device, one command at a time, the replies' parsers;
# and localisation on the factory map from odometry and scans.
roboclean_component(neato_serial DIR neato_serial
  USES agents base serial
  SOURCES
    console_reply.cpp
    console.cpp
    console_device.cpp
    localizer.cpp
  LINKS fmt::fmt)
