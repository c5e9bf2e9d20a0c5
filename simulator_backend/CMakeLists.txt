# Adapter: the simulated factory behind the RobotBackend port, and a Neato-compatible HTTPS
# server and Valetudo-compatible HTTP servers in front of it (roboclean sim serve).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(OpenSSL REQUIRED)
roboclean_component(simulator DIR simulator_backend
  USES agents base
  SOURCES
    sim_world.cpp
    simulator_backend.cpp
    neato_server/https_server.cpp
    neato_server/neato_server.cpp
    neato_server/neato_server_robot.cpp
    neato_server/tls_certs.cpp
    valetudo_server/valetudo_server.cpp
  LINKS PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json
    Threads::Threads)
