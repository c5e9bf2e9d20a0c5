# The running service: wiring from the config, the daemon's lifecycle (sd_notify, signals,
# reload), task intake, the planner, the allergen pipeline, the recorder.
roboclean_component(service DIR daemon/service
  USES agents base api config mqtt mqtt_bridge neato neato_serial nir_link nir_station simulator speech_voice store
    valetudo
  SOURCES
    allergen_pipeline.cpp
    daemon.cpp
    deadline_watch.cpp
    fleet_recorder.cpp
    floor_publisher.cpp
    planner.cpp
    reload_plan.cpp
    robocleand.cpp
    task_intake.cpp
    voice.cpp
    wiring.cpp
    zone_sync.cpp
  LINKS PkgConfig::LIBSYSTEMD spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)
