# Wiring: configuration, the command-line tool and the robocleand service.
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(spdlog REQUIRED)
roboclean_component(roboclean_daemon
  SOURCES
    allergen_pipeline.cpp
    real_executor.cpp
    toml_errors.cpp
    zones_file.cpp
    config/config_backend.cpp
    config/config_load.cpp
    config/config_parse.cpp
    config/config_reader.cpp
    config/endpoint.cpp
    config/secrets.cpp
    api/controller.cpp
    api/event_hub.cpp
    api/http_api.cpp
    api/json.cpp
    api/metrics.cpp
    service/daemon.cpp
    service/fleet_recorder.cpp
    service/logging.cpp
    service/planner.cpp
    service/robocleand.cpp
    service/task_intake.cpp
    service/token.cpp
    service/wiring.cpp
    store/sqlite.cpp
    store/sqlite_store.cpp
    cli/api_client.cpp
    cli/args.cpp
    cli/operator_command.cpp
    cli/bench_command.cpp
    cli/map_command.cpp
    cli/nir_command.cpp
    cli/nir_model_command.cpp
    cli/nir_scan_command.cpp
    cli/nir_sensor_command.cpp
    cli/scenario_command.cpp
    cli/sim_command.cpp
    scenario/scenario_family.cpp
    scenario/scenario_file.cpp
    scenario/scenario_report.cpp
    scenario/scenario_runner.cpp
  DEPS roboclean_agents roboclean_simulator roboclean_nir roboclean_neato tomlplusplus::tomlplusplus
    nlohmann_json::nlohmann_json PkgConfig::SQLITE3 PkgConfig::HTTPLIB PkgConfig::LIBSYSTEMD
    spdlog::spdlog Threads::Threads)

add_executable(roboclean cli/main.cpp)
target_compile_options(roboclean PRIVATE ${ROBOCLEAN_WARNINGS})
target_link_libraries(roboclean PRIVATE roboclean_daemon)

add_executable(robocleand robocleand_main.cpp)
target_compile_options(robocleand PRIVATE ${ROBOCLEAN_WARNINGS})
target_link_libraries(robocleand PRIVATE roboclean_daemon)

install(TARGETS roboclean RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS robocleand RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
