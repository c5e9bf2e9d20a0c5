# Adapter: the Neato cloud (Beehive + Nucleo) behind the RobotBackend port.
pkg_check_modules(CURL REQUIRED IMPORTED_TARGET libcurl)
find_package(OpenSSL REQUIRED)
find_package(spdlog REQUIRED)
roboclean_component(roboclean_neato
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
  DEPS roboclean_agents PkgConfig::CURL OpenSSL::Crypto spdlog::spdlog
       nlohmann_json::nlohmann_json Threads::Threads)

# Record mode for someone with real robots (not run by the tests).
add_executable(neato-record record_main.cpp)
target_compile_options(neato-record PRIVATE ${ROBOCLEAN_WARNINGS})
target_link_libraries(neato-record PRIVATE roboclean_neato)
