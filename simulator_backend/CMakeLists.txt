# Adapter: the simulated factory behind the RobotBackend port, and a Neato-compatible HTTPS
# server and Valetudo-compatible HTTP servers in front of it (roboclean sim serve), and emulated
# Botvac serial consoles on ptys (roboclean sim serial).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(OpenSSL REQUIRED)
roboclean_component(simulator DIR simulator_backend
  USES agents base serial
  SOURCES
    sim_world.cpp
    botvac/botvac_body.cpp
    botvac/botvac_console.cpp
    botvac/botvac_server.cpp
    simulator_backend.cpp
    neato_server/https_server.cpp
    neato_server/neato_server.cpp
    neato_server/neato_server_robot.cpp
    neato_server/tls_certs.cpp
    valetudo_server/valetudo_server.cpp
  LINKS PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto nlohmann_json::nlohmann_json
    Threads::Threads)
