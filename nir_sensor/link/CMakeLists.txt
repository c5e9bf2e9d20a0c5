# The link half of nir_sensor: transports, the NIRONE protocol, the emulator, allergen hits.
pkg_check_modules(SDBUSCPP REQUIRED IMPORTED_TARGET sdbus-c++)
roboclean_component(nir_link DIR nir_sensor/link
  USES agents base serial
  SOURCES
    nirone_client.cpp
    material_library.cpp
    nirone_emulator.cpp
    emulator_server.cpp
    reconnect.cpp
    rfcomm_transport.cpp
    ble_transport.cpp
    allergen_detector.cpp
  LINKS PkgConfig::SDBUSCPP nlohmann_json::nlohmann_json Threads::Threads)
