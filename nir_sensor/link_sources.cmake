# The link half of nir_sensor: transports, the NIRONE protocol, the emulator, allergen hits.
set(NIR_LINK_SOURCES ${NIR_LINK_SOURCES}
  link/fd_transport.cpp
  link/nirone_client.cpp
  link/material_library.cpp
  link/nirone_emulator.cpp
  link/emulator_server.cpp
  link/reconnect.cpp
  link/rfcomm_transport.cpp
  link/ble_transport.cpp
  link/allergen_detector.cpp
  # One sensor's loop over both halves (link + spectral): scans in, allergen hits out.
  sensor_station.cpp)
