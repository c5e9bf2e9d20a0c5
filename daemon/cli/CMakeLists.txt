# The roboclean command-line tool: operator commands over the control API, and the offline tools
# (map, scenario, bench, nir, sim serve, sim valetudo, sim serial, valetudo calibrate,
# neato-serial probe).
roboclean_component(cli DIR daemon/cli
  USES agents api base config neato neato_serial nir_link nir_spectral scenario serial simulator
    valetudo
  SOURCES
    api_client.cpp
    args.cpp
    operator_command.cpp
    say_command.cpp
    bench_command.cpp
    bench_urgent.cpp
    bench_localisation.cpp
    bench_serial.cpp
    bench_optimum.cpp
    map_command.cpp
    nir_command.cpp
    nir_evaluate_command.cpp
    nir_model_command.cpp
    nir_options.cpp
    nir_scan_command.cpp
    nir_sensor_command.cpp
    record_command.cpp
    scenario_command.cpp
    sim_command.cpp
    sim_serial_command.cpp
    neato_serial_command.cpp
    valetudo_command.cpp
  LINKS PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
# Each command file has its own file-local kUsage and helpers: not one translation unit.
set_target_properties(roboclean_cli PROPERTIES UNITY_BUILD OFF)
