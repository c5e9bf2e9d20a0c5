# The control API: handlers free of HTTP (Controller), the HTTP server, the event stream,
# /metrics and the bearer token. It reaches the service only through service_port.hpp.
roboclean_component(api DIR daemon/api
  USES agents base speech_language store
  SOURCES controller.cpp controller_alerts.cpp controller_floor.cpp controller_record.cpp
    controller_robots.cpp controller_tasks.cpp controller_zones.cpp csv.cpp event_hub.cpp
    handler_support.cpp host_check.cpp http_api.cpp json.cpp metrics.cpp request_checks.cpp
    safe_text.cpp speech_answers.cpp speech_executor.cpp speech_handler.cpp token.cpp
  LINKS PkgConfig::HTTPLIB nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
