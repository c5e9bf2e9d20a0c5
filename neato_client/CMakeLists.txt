# Adapter: the Neato cloud (Beehive + Nucleo) behind the RobotBackend port.
pkg_check_modules(CURL REQUIRED IMPORTED_TARGET libcurl)
find_package(OpenSSL REQUIRED)
roboclean_component(neato DIR neato_client
  USES agents base
  SOURCES
    beehive_client.cpp
    clean_params.cpp
    curl_transport.cpp
    neato_backend.cpp
    neato_client.cpp
    nucleo_client.cpp
    recording_transport.cpp
    retry.cpp
    signing.cpp
    state_parser.cpp
    work_pool.cpp
    zone_boundaries.cpp
  LINKS PkgConfig::CURL OpenSSL::Crypto spdlog::spdlog nlohmann_json::nlohmann_json
    Threads::Threads)

# Record mode for someone with real robots (not run by the tests).
roboclean_executable(neato-record MAIN neato_client/record_main.cpp USES neato)
