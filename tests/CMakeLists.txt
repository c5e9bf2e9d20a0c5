find_package(GTest REQUIRED)
include(GoogleTest)

# Every #include of our sources against the component graph (cmake/components.cmake), and the
# graph against the one docs/architecture.md draws.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME dependency_rules
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_dependencies.py
                 --graph ${PROJECT_BINARY_DIR}/components.json --root ${PROJECT_SOURCE_DIR})
add_test(NAME dependency_rules_catch_a_forbidden_include
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_dependencies.py
                 --graph ${PROJECT_BINARY_DIR}/components.json --root ${PROJECT_SOURCE_DIR}
                 --self-test)

# The suites that run threads of their own: label "threaded", built together by the target
# threaded_tests; tools/tsan.sh runs them under ThreadSanitizer. (Not robocleand_clock_test: it
# preloads libfaketime, whose own unsynchronised reads of its offset file TSan reports.)
set(ROBOCLEAN_THREADED_TESTS robocleand_test robocleand_wiring_test daemon_intake_test robocleand_mqtt_test
    daemon_http_api_test neato_soak_test
    allergen_pipeline_test neato_client_test neato_cassette_test neato_sim_server_test
    nir_ble_test nir_station_test base_test neato_serial_test speech_front_end_test valetudo_test)

# roboclean_test(<name> SOURCES ... DEPS ... [FIXTURE f] [TIMEOUT s] [SERIAL]): one gtest
# binary, every case visible to ctest; FIXTURE names a ctest fixture (FIXTURES_SETUP elsewhere)
# every case requires; TIMEOUT (default 120 s) is per case; SERIAL runs each case with no other
# test beside it (real-time audio, which a loaded machine makes drop samples).
function(roboclean_test name)
  cmake_parse_arguments(ARG "SERIAL" "FIXTURE;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(labels "")
  if(name IN_LIST ROBOCLEAN_THREADED_TESTS)
    set(labels LABELS threaded)
  endif()
  if(ARG_SERIAL)
    list(APPEND labels RUN_SERIAL TRUE)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${ROBOCLEAN_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    ROBOCLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ROBOCLEAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_include_directories(${name} PRIVATE ${ROBOCLEAN_TEST_INCLUDE_ROOT})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main GTest::gmock)
  if(ARG_FIXTURE)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT ${ARG_TIMEOUT} FIXTURES_REQUIRED ${ARG_FIXTURE} ${labels})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT} ${labels})
  endif()
endfunction()

roboclean_test(base_test
  SOURCES base/virtual_executor_test.cpp base/real_executor_test.cpp base/time_test.cpp
  DEPS roboclean_base)

roboclean_test(agents_core_test
  SOURCES
    agents/factory_map_test.cpp
    agents/pathfinding_test.cpp
    agents/zone_test.cpp
    agents/estimates_test.cpp
    agents/bid_strategy_test.cpp
    agents/allergen_tasks_test.cpp
    agents/in_flight_test.cpp
    agents/in_process_bus_test.cpp
  DEPS roboclean_agents)

roboclean_test(contract_net_test
  SOURCES agents/contract_net_test.cpp agents/exchange_test.cpp agents/adoption_test.cpp agents/fault_soak_test.cpp
    agents/operator_command_test.cpp agents/preemption_test.cpp
  DEPS roboclean_simulator
  TIMEOUT 360)  # the fault soak's 200 seeded runs take minutes under the sanitizers

roboclean_test(simulator_test
  SOURCES simulator_backend/sim_world_test.cpp simulator_backend/simulator_backend_test.cpp
    simulator_backend/botvac_test.cpp
  DEPS roboclean_simulator)

roboclean_test(cli_test
  SOURCES daemon/cli_map_test.cpp daemon/zones_file_test.cpp
    daemon/scenario_test.cpp daemon/cli_nir_test.cpp daemon/urgent_family_test.cpp
    daemon/localisation_test.cpp daemon/optimum_test.cpp
  DEPS roboclean_cli roboclean_scenario)
add_dependencies(cli_test roboclean)

roboclean_test(neato_serial_test
  SOURCES neato_serial/console_reply_test.cpp neato_serial/console_test.cpp
    neato_serial/emulator_console_test.cpp neato_serial/driver_test.cpp
    neato_serial/serial_fleet_test.cpp
  DEPS roboclean_neato_serial roboclean_simulator TIMEOUT 400)
add_dependencies(neato_serial_test roboclean)

# The real robocleand on backend.kind = "neato_serial" against emulated Botvacs.
roboclean_test(robocleand_serial_test
  SOURCES neato_serial/robocleand_serial_test.cpp
  DEPS roboclean_neato_serial roboclean_simulator roboclean_service TIMEOUT 400)
add_dependencies(robocleand_serial_test robocleand)

roboclean_test(nir_link_test
  SOURCES nir_link/nirone_tty_test.cpp nir_link/rfcomm_reconnect_test.cpp
    nir_link/allergen_detector_test.cpp
  DEPS roboclean_nir_link)

roboclean_test(nir_ble_test
  SOURCES nir_link/ble_transport_test.cpp nir_link/fake_bluez.cpp
  DEPS roboclean_nir_link)

include(nir_sensor/spectral_tests.cmake)

roboclean_test(neato_client_test
  SOURCES
    neato_client/signing_test.cpp
    neato_client/state_parser_test.cpp
    neato_client/neato_client_test.cpp
    neato_client/neato_backend_test.cpp
    neato_client/neato_faults_test.cpp
  DEPS roboclean_neato)

roboclean_test(neato_cassette_test
  SOURCES neato_client/cassette_test.cpp neato_client/replay_server.cpp
    neato_client/cassette_secrets_test.cpp neato_client/curl_transport_test.cpp
  DEPS roboclean_neato roboclean_simulator)

# A bounded slice of the fault soak (3 seeded runs); ROBOCLEAN_SOAK_RUNS=50 for the full set.
roboclean_test(neato_soak_test
  SOURCES neato_client/neato_soak_test.cpp
  DEPS roboclean_neato roboclean_simulator)

roboclean_test(neato_sim_server_test
  SOURCES neato_client/sim_server_e2e_test.cpp
  DEPS roboclean_neato roboclean_simulator roboclean_cli)

roboclean_test(valetudo_test
  SOURCES valetudo/calibration_test.cpp valetudo/valetudo_state_test.cpp
    valetudo/valetudo_backend_test.cpp valetudo/fixtures_test.cpp valetudo/event_stream_test.cpp
    valetudo/valetudo_fleet_test.cpp
  DEPS roboclean_valetudo roboclean_simulator)

roboclean_test(nir_station_test
  SOURCES nir_sensor/sensor_station_test.cpp
  DEPS roboclean_nir_station)

roboclean_test(allergen_pipeline_test
  SOURCES daemon/allergen_pipeline_test.cpp
  DEPS roboclean_service)

roboclean_test(daemon_config_test
  SOURCES daemon/config_test.cpp daemon/endpoint_test.cpp daemon/secret_files_test.cpp
          daemon/api_config_test.cpp daemon/config_speech_test.cpp daemon/mqtt_config_test.cpp
  DEPS roboclean_config)

roboclean_test(daemon_reload_test
  SOURCES daemon/reload_plan_test.cpp
  DEPS roboclean_service)

roboclean_test(daemon_store_test
  SOURCES daemon/store_test.cpp daemon/store_trouble_test.cpp daemon/store_record_test.cpp
  DEPS roboclean_store)

roboclean_test(robocleand_test
  SOURCES daemon/robocleand_test.cpp
  DEPS roboclean_service)
add_dependencies(robocleand_test robocleand roboclean)

# The voice end to end: espeak-ng speech into robocleand's microphone FIFO, a task and a spoken
# reply out. Serial: the ALSA case captures in real time, and under the sanitizers beside other
# tests it lost samples and heard another sentence (once in CI, 2026-12-25).
roboclean_test(robocleand_voice_test
  SOURCES daemon/robocleand_voice_test.cpp
  DEPS roboclean_service SERIAL)
add_dependencies(robocleand_voice_test robocleand)

# The real robocleand with its database (corrupt file, retention) and its secrets (never leaked).
roboclean_test(robocleand_store_test
  SOURCES daemon/robocleand_store_test.cpp daemon/secrets_leak_test.cpp
  DEPS roboclean_service)
add_dependencies(robocleand_store_test robocleand roboclean)

# The operator's handlers (zones, alerts with their spectrum, the hygiene record) on the real
# fleet in virtual time.
roboclean_test(daemon_controller_test
  SOURCES daemon/controller_operator_test.cpp
  DEPS roboclean_service)

roboclean_test(daemon_http_api_test
  SOURCES daemon/http_api_test.cpp
  DEPS roboclean_api)

# A few hundred hostile raw requests against the real robocleand (docs: daemon/api/README.md).
roboclean_test(robocleand_hostile_test
  SOURCES daemon/hostile_sweep_test.cpp
  DEPS roboclean_service)
add_dependencies(robocleand_hostile_test robocleand)

# kill -9 at seeded moments under a stream of tasks, robots on `roboclean sim serve`.
roboclean_test(robocleand_crash_test
  SOURCES daemon/crash_recovery_test.cpp
  DEPS roboclean_service)
add_dependencies(robocleand_crash_test robocleand roboclean)

roboclean_test(robocleand_clock_test
  SOURCES daemon/robocleand_clock_test.cpp
  DEPS roboclean_service)
add_dependencies(robocleand_clock_test robocleand)

roboclean_test(dashboard_test
  SOURCES daemon/dashboard_test.cpp daemon/dashboard_zones_test.cpp
  DEPS roboclean_service)
add_dependencies(dashboard_test robocleand roboclean)

roboclean_test(dashboard_operator_test
  SOURCES daemon/dashboard_operator_test.cpp
  DEPS roboclean_service)
add_dependencies(dashboard_operator_test robocleand)

roboclean_test(robocleand_wiring_test
  SOURCES daemon/robocleand_wiring_test.cpp
  DEPS roboclean_service)
add_dependencies(robocleand_wiring_test robocleand roboclean)

# A zone changed through the API moves its boundary on robots behind `roboclean sim serve`.
roboclean_test(robocleand_neato_zone_test
  SOURCES daemon/neato_zone_sync_test.cpp
  DEPS roboclean_service)
add_dependencies(robocleand_neato_zone_test robocleand roboclean)

roboclean_test(systemd_unit_test
  SOURCES systemd/unit_test.cpp
  DEPS roboclean_config)
add_dependencies(systemd_unit_test robocleand)

roboclean_test(daemon_intake_test
  SOURCES daemon/task_intake_test.cpp daemon/store_full_test.cpp daemon/speech_executor_test.cpp
    daemon/fleet_recorder_test.cpp
  DEPS roboclean_service)

roboclean_test(speech_language_test
  SOURCES speech/language_test.cpp speech/grammar_test.cpp
  DEPS roboclean_speech_language)

roboclean_test(speech_voice_test
  SOURCES speech/adapt_tool_test.cpp speech/endpointer_test.cpp speech/mllr_file_test.cpp
    speech/recognizer_test.cpp
  DEPS roboclean_speech_voice roboclean_speech_language roboclean_config)

roboclean_test(speech_front_end_test
  SOURCES speech/voice_front_end_test.cpp
  DEPS roboclean_speech_voice roboclean_speech_language)

add_custom_target(threaded_tests)
add_dependencies(threaded_tests ${ROBOCLEAN_THREADED_TESTS})

# MQTT: the outbox, the topic parser and the discovery schema without a broker; then the real
# robocleand against Debian's real mosquitto (TLS, passwords, ACL).
pkg_check_modules(MOSQUITTO_TEST REQUIRED IMPORTED_TARGET libmosquitto)
roboclean_test(mqtt_unit_test
  SOURCES mqtt/mqtt_unit_test.cpp
  DEPS roboclean_mqtt_bridge)
roboclean_test(robocleand_mqtt_test
  SOURCES mqtt/robocleand_mqtt_test.cpp
  DEPS roboclean_service PkgConfig::MOSQUITTO_TEST)
add_dependencies(robocleand_mqtt_test robocleand)
