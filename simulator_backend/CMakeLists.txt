# Adapter: the simulated factory behind the RobotBackend port, and a Neato-compatible HTTPS
# server in front of it.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(OpenSSL REQUIRED)
roboclean_component(roboclean_simulator
  SOURCES
    sim_world.cpp
    simulator_backend.cpp
    neato_server/https_server.cpp
    neato_server/neato_server.cpp
    neato_server/neato_server_robot.cpp
    neato_server/tls_certs.cpp
  DEPS roboclean_agents PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto
       nlohmann_json::nlohmann_json Threads::Threads)
