# The Botvac's USB serial console: the device, one command at a time, the replies' parsers;
# and localisation on the factory map from odometry and scans.
roboclean_component(neato_serial DIR neato_serial
  USES agents base serial neato
  SOURCES
    console_reply.cpp
    console.cpp
    console_device.cpp
    localizer.cpp
    driver.cpp
    skey.cpp
    zone_run.cpp
    serial_backend.cpp
  LINKS fmt::fmt spdlog::spdlog)
