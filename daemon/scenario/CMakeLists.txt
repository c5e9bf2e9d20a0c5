# Scenarios: the whole system on the simulator in virtual time, and the benchmark family.
roboclean_component(scenario DIR daemon/scenario
  USES agents base config neato_serial simulator
  SOURCES scenario_family.cpp scenario_file.cpp scenario_report.cpp scenario_runner.cpp
    urgent_family.cpp localisation_run.cpp serial_clean_run.cpp
  LINKS tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
