// The running service: builds the parts from a validated config, runs the agents' executor on
// the calling thread, and handles reload (SIGHUP) and stop (SIGTERM/SIGINT) from a signalfd.
#pragma once

#include <memory>
#include <thread>

#include "base/logging.hpp"
#include "base/real_executor.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/api/event_hub.hpp"
#include "daemon/api/http_api.hpp"
#include "daemon/api/metrics.hpp"
#include "daemon/config/config_load.hpp"
#include "daemon/mqtt/mqtt_bridge.hpp"
#include "daemon/service/deadline_watch.hpp"
#include "daemon/service/fleet_recorder.hpp"
#include "daemon/service/floor_publisher.hpp"
#include "daemon/service/metered_backend.hpp"
#include "daemon/service/planner.hpp"
#include "daemon/service/task_intake.hpp"
#include "daemon/service/voice.hpp"
#include "daemon/service/wiring.hpp"
#include "daemon/service/zone_sync.hpp"
#include "mqtt_client/mosquitto_link.hpp"

namespace roboclean::service {

class Daemon {
 public:
  Daemon(config::DaemonConfig config, config::LoadOptions load);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Blocks SIGTERM, SIGINT and SIGHUP in every thread; call before any thread is made.
  static void block_signals();
  // Runs until stopped; returns the exit code.
  int run();

 private:
  // What start() found, for its log line and event.
  struct StartFigures {
    size_t restored = 0;   // unfinished tasks from the store
    size_t caught_up = 0;  // scheduled tasks missed while down, made now
    size_t kept_out = 0;   // robots an operator had taken out of service
  };
  Result<void> start();
  Result<std::string> open_state();
  Result<StartFigures> start_fleet();
  Result<void> start_watchers(StartFigures& figures);
  Result<void> start_api(const std::string& token);
  Result<void> start_voice();
  void start_mqtt();
  void stop_mqtt();
  void announce_ready(const StartFigures& figures);
  void reload();
  void shutdown();
  void heartbeat();
  void prune_store();  // finished tasks past the retention; then again a day later
  Result<size_t> keep_robots_out_of_service();
  void record_alert(const service::HandledHit& hit);
  std::string status_line() const;
  void notify(const std::string& message) const;
  void signal_loop();

  RealExecutor executor_;
  config::DaemonConfig config_;
  config::LoadOptions load_;
  std::shared_ptr<spdlog::logger> log_;
  api::Metrics metrics_;
  api::EventHub hub_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<RobotBackend> backend_;
  std::unique_ptr<MeteredBackend> metered_;
  Fleet fleet_;
  std::unique_ptr<FleetRecorder> recorder_;
  std::unique_ptr<ZoneBoundarySync> zone_sync_;  // Neato only: changed zones reach the robots
  std::unique_ptr<TaskIntake> intake_;
  std::unique_ptr<Planner> planner_;
  api::ServiceInfo info_;
  std::unique_ptr<api::Controller> controller_;
  std::unique_ptr<FloorPublisher> floor_publisher_;
  std::unique_ptr<DeadlineWatch> deadline_watch_;
  std::unique_ptr<api::HttpApi> http_;
  std::unique_ptr<service::AllergenPipeline> sensors_;
  std::unique_ptr<Voice> voice_;                          // [speech]: the microphones
  std::unique_ptr<mqtt::MosquittoLink> mqtt_link_;        // [mqtt]: the broker
  std::unique_ptr<mqtt_bridge::MqttBridge> mqtt_bridge_;  // the fleet on it
  Duration heartbeat_period_{5000};
  bool watchdog_ = false;
  bool stopping_ = false;
  int exit_code_ = 0;
  bool store_corrupt_ = false;  // start() failed on a corrupt database: kExitDataCorrupt
  int signal_fd_ = -1;
  int wake_fd_ = -1;
  std::thread signal_thread_;
};

}  // namespace roboclean::service
