// The allergen wiring of the daemon: one SensorStation per configured NIRONE sensor, hits into
// the JSON-lines allergen log and, on the agents' executor, into AllergenTasks. In simulator mode
// an emulated sensor rides on each simulated robot and sees the material of the cell it cleans.
//
// Threads: every station scans on its own thread; a hit is logged (fsync) there, then posted to
// the executor, where the task is decided. create(), start(), stop() and the destructor are for
// the executor thread (or before it runs / after it stopped); destroy the pipeline before the
// fleet and the simulator backend it was given.
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "agents/allergen_tasks.hpp"
#include "agents/fleet.hpp"
#include "agents/floor_view.hpp"
#include "base/executor.hpp"
#include "daemon/api/service_port.hpp"
#include "nir_sensor/link/allergen_detector.hpp"
#include "nir_sensor/link/emulator_server.hpp"
#include "nir_sensor/link/nirone_emulator.hpp"
#include "nir_sensor/link/reconnect.hpp"
#include "nir_sensor/station/sensor_config.hpp"
#include "nir_sensor/station/sensor_station.hpp"

namespace roboclean::service {

struct AllergenPipelineConfig {
  std::vector<nir::AllergenSensorConfig> sensors;
  std::string log_path;                         ///< the JSON-lines allergen log
  int32_t priority = 0;                         ///< of allergen tasks (smaller is more important)
  Duration deadline{std::chrono::minutes(15)};  ///< from the hit
  std::string floor_material = "dust";  ///< what an emulator sees on a cell without material
  /// How allergen tasks are submitted (the daemon: its durable intake); empty: the fleet.
  AllergenTasks::Submit submit;
  /// Where the cells of a spill are quarantined until its task ends (the backend's routes).
  AllergenTasks::Containment containment;
  /// Errors, rejections and hits, one line each (the daemon sends them to the journal).
  std::function<void(const std::string&)> log;
};

/// A hit after the task decision, on the executor; the steady times trace its way through.
struct HandledHit {
  nir::AllergenHit hit;
  AllergenDecision decision;
  std::string evidence;  ///< JSON: the spectrum and class limits behind the hit (the alert's)
  std::chrono::steady_clock::time_point scanned;  ///< the scan completing the run was read
  std::chrono::steady_clock::time_point logged;   ///< the log line was fsync'ed
  std::chrono::steady_clock::time_point queued;   ///< AllergenTasks decided (task submitted)
};

class AllergenPipeline final : public FleetObserver {
 public:
  /// Loads the models, opens the log and, for emulated sensors, starts an emulator on a pty.
  /// @p floor: the simulated floor whose cleaned cells drive the emulators (simulator mode).
  /// @p clock stamps scans and must be real time (the links poll against it).
  static Result<std::unique_ptr<AllergenPipeline>> create(Executor& executor, FleetControl& fleet,
                                                          const Clock& clock,
                                                          AllergenPipelineConfig config,
                                                          FloorView* floor = nullptr);
  ~AllergenPipeline() override;
  AllergenPipeline(const AllergenPipeline&) = delete;
  AllergenPipeline& operator=(const AllergenPipeline&) = delete;

  /// Starts every station's scanning thread.
  void start();
  /// Stops and joins them (a scan in flight finishes first, bounded by the link timeouts).
  void stop();

  /// Called on the executor after each hit's task decision.
  void on_hit_handled(std::function<void(const HandledHit&)> observer) {
    observer_ = std::move(observer);
  }

  std::vector<api::SensorStatus> status() const;
  /// The emulator of an emulated sensor (tests, the dashboard's simulator view), else null.
  nir::NironeEmulator* emulator(const std::string& sensor);
  nir::SensorStation* station(const std::string& sensor);
  const nir::AllergenSensorConfig* sensor_config(const std::string& sensor) const;
  const AllergenTasks& tasks() const { return tasks_; }
  /// The zone a robot is taken to be cleaning now (what a robot-mounted sensor's hit names).
  std::optional<ZoneId> robot_zone(RobotId robot) const;
  /// Whether the robot sits on its base, as last polled (for white_tile_on_base).
  bool robot_docked(RobotId robot) const;

  void on_robot_changed(const RobotView& robot) override;

 private:
  struct Sensor {
    nir::AllergenSensorConfig config;
    std::unique_ptr<nir::NironeEmulator> emulator;
    std::unique_ptr<nir::EmulatorServer> server;
    std::unique_ptr<nir::SensorStation> station;
  };

  AllergenPipeline(Executor& executor, FleetControl& fleet, AllergenPipelineConfig config,
                   nir::AllergenLog log, FloorView* floor);
  void on_cell_cleaned(const FloorView::CleanedCell& cell);
  void show_material(RobotId robot, const std::string& material);
  void handle_hit(const nir::StationHit& hit);  // on a station's thread
  void log(const std::string& line) const;

  Executor& executor_;
  FleetControl& fleet_;
  AllergenPipelineConfig config_;
  FloorView* floor_;
  std::vector<Sensor> sensors_;
  std::mutex log_mutex_;
  nir::AllergenLog log_;
  AllergenTasks tasks_;
  mutable std::mutex zones_mutex_;
  std::map<RobotId, ZoneId> robot_zone_;
  // Executor only: the last cell each robot's emulator was shown a material on (the spill).
  std::map<RobotId, Cell> material_cell_;
  std::map<RobotId, std::optional<TaskId>> last_run_;  // executor only
  std::set<RobotId> docked_;
  std::function<void(const HandledHit&)> observer_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace roboclean::service
