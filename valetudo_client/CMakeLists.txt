# Adapter: Valetudo robots on the plant LAN (REST API v2) behind the RobotBackend port. HTTP goes
# through the neato component's libcurl transport and work pool.
find_package(OpenSSL REQUIRED)
roboclean_component(valetudo DIR valetudo_client
  USES agents base neato
  SOURCES
    calibration.cpp
    valetudo_backend.cpp
    valetudo_client.cpp
    valetudo_state.cpp
  LINKS OpenSSL::Crypto spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
