// Allergen hits become urgent cleaning tasks: one task per zone at a time, with the configured
// allergen priority and a deadline counted from the hit. Pure: runs on the agents' executor.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>

#include "agents/fleet.hpp"

namespace roboclean {

struct AllergenTaskConfig {
  int32_t priority = 0;                         // smaller is more important; 0 beats the default 1
  Duration deadline{std::chrono::minutes(15)};  // from the hit
};

/// What the daemon passes on from nir_sensor's AllergenHit (agents does not see nir_sensor).
struct AllergenSighting {
  ZoneId zone = 0;
  std::string material;
  double score = 0;
  TimePoint time{};
  std::string sensor;
  std::optional<RobotId> robot;
  std::optional<Cell> cell;          // where it was seen, when the floor is known (simulator)
  std::optional<int32_t> priority;   // the sensor's own, else AllergenTaskConfig's
  std::optional<Duration> deadline;  // likewise
};

enum class AllergenOutcome : uint8_t { Submitted, AlreadyPending, Failed };

struct AllergenDecision {
  AllergenOutcome outcome = AllergenOutcome::Failed;
  std::optional<TaskId> task;  // the new task, or the one still pending
  std::string error;           // why submit failed (unknown zone, ...)
};

class AllergenTasks final : public FleetObserver {
 public:
  /// How a task enters the fleet: FleetControl::submit, or the daemon's durable intake.
  using Submit = std::function<Result<TaskRecord>(const TaskRequest&)>;
  /// Where the cells a spill was seen on are kept out of every route until its task ends
  /// (RobotBackend::quarantine); empty: nowhere.
  struct Containment {
    std::function<void(TaskId, const std::vector<Cell>&)> hold;
    std::function<void(TaskId)> release;
  };

  AllergenTasks(FleetControl& fleet, AllergenTaskConfig config, Submit submit = {},
                Containment containment = {});
  ~AllergenTasks() override;
  AllergenTasks(const AllergenTasks&) = delete;
  AllergenTasks& operator=(const AllergenTasks&) = delete;

  AllergenDecision on_hit(const AllergenSighting& hit);
  void on_task_changed(const TaskRecord& task) override;
  std::optional<TaskId> pending(ZoneId zone) const;

 private:
  FleetControl& fleet_;
  AllergenTaskConfig config_;
  Submit submit_;
  Containment containment_;
  std::map<ZoneId, TaskId> pending_;
  std::map<TaskId, std::vector<Cell>> held_;  // quarantined cells, by the task that cleans them
  void contain(TaskId task, const AllergenSighting& hit);
};

}  // namespace roboclean
