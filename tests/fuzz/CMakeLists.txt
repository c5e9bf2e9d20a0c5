# libFuzzer targets (ROBOCLEAN_FUZZ, clang only): one per parser of outside input, each linked
# with the component it exercises. tools/fuzz.sh runs them; here each is also a plain ctest that
# runs the target once over its seed corpus (corpus/<name>/) and its regression inputs
# (regressions/<name>/), without fuzzing.
add_custom_target(fuzz_targets)

# roboclean_fuzz_target(<name> DEPS <libraries>...): tests/fuzz/<name>_fuzz.cpp -> <name>_fuzz.
function(roboclean_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  set(target ${name}_fuzz)
  add_executable(${target} ${name}_fuzz.cpp)
  target_compile_options(${target} PRIVATE ${ROBOCLEAN_WARNINGS})
  target_compile_definitions(${target} PRIVATE ROBOCLEAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${target} PRIVATE ${ROBOCLEAN_TEST_INCLUDE_ROOT})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_targets ${target})
  # -runs=0: execute every input of the directories once, then stop.
  add_test(NAME fuzz_${name}_inputs
           COMMAND ${target} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set_tests_properties(fuzz_${name}_inputs PROPERTIES TIMEOUT 120 LABELS fuzz)
endfunction()

roboclean_fuzz_target(factory_map DEPS roboclean_agents)
roboclean_fuzz_target(zones_toml DEPS roboclean_config)
roboclean_fuzz_target(config_toml DEPS roboclean_config)
roboclean_fuzz_target(scenario_toml DEPS roboclean_scenario)
roboclean_fuzz_target(neato_state DEPS roboclean_neato)
roboclean_fuzz_target(neato_client DEPS roboclean_neato)
roboclean_fuzz_target(valetudo_client DEPS roboclean_valetudo)
roboclean_fuzz_target(valetudo_sse DEPS roboclean_valetudo)
roboclean_fuzz_target(time DEPS roboclean_neato)
roboclean_fuzz_target(nirone DEPS roboclean_nir_link)
roboclean_fuzz_target(spectra_csv DEPS roboclean_nir_spectral)
roboclean_fuzz_target(model_file DEPS roboclean_nir_spectral)
roboclean_fuzz_target(api_controller DEPS roboclean_service)
roboclean_fuzz_target(speech_command DEPS roboclean_speech_language)
roboclean_fuzz_target(mllr_file DEPS roboclean_speech_voice)
roboclean_fuzz_target(mqtt_inbound DEPS roboclean_mqtt_bridge)
roboclean_fuzz_target(neato_serial_reply DEPS roboclean_neato_serial)
roboclean_fuzz_target(botvac_console DEPS roboclean_simulator)
