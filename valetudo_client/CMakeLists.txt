# Adapter: Valetudo robots on the plant LAN (REST API v2) behind the RobotBackend port. HTTP goes
# through the neato component's libcurl transport and work pool; the state streams (SSE) through
# libcurl directly.
pkg_check_modules(CURL REQUIRED IMPORTED_TARGET libcurl)
find_package(OpenSSL REQUIRED)
roboclean_component(valetudo DIR valetudo_client
  USES agents base neato
  SOURCES
    attribute_follower.cpp
    calibration.cpp
    event_stream.cpp
    valetudo_backend.cpp
    valetudo_client.cpp
    valetudo_state.cpp
  LINKS PkgConfig::CURL OpenSSL::Crypto spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
