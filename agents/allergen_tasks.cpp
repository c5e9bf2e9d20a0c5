#include "agents/allergen_tasks.hpp"

#include <fmt/format.h>

namespace roboclean {

AllergenTasks::AllergenTasks(FleetControl& fleet, AllergenTaskConfig config, Submit submit)
    : fleet_(fleet), config_(config), submit_(std::move(submit)) {
  if (!submit_) submit_ = [this](const TaskRequest& r) { return fleet_.submit(r); };
  fleet_.add_observer(this);
}

AllergenTasks::~AllergenTasks() {
  fleet_.remove_observer(this);
}

std::optional<TaskId> AllergenTasks::pending(ZoneId zone) const {
  auto it = pending_.find(zone);
  if (it == pending_.end()) return std::nullopt;
  return it->second;
}

AllergenDecision AllergenTasks::on_hit(const AllergenSighting& hit) {
  if (auto it = pending_.find(hit.zone); it != pending_.end()) {
    // Trust the fleet over our bookkeeping: a missed notification must not block the zone.
    auto record = fleet_.task(it->second);
    if (record && !is_final(record->task.state)) {
      return {AllergenOutcome::AlreadyPending, it->second, {}};
    }
    pending_.erase(it);
  }
  TaskRequest request;
  request.zone = hit.zone;
  request.deadline = hit.time + hit.deadline.value_or(config_.deadline);
  request.priority = hit.priority.value_or(config_.priority);
  request.origin = TaskOrigin::Allergen;
  request.note = fmt::format("allergen {} (score {:.2f}) seen by {}{}", hit.material, hit.score,
                             hit.sensor, hit.robot ? fmt::format(" on robot {}", *hit.robot) : "");
  auto submitted = submit_(request);
  if (!submitted) {
    return {AllergenOutcome::Failed, std::nullopt,
            fmt::format("zone {}: {}", hit.zone, submitted.error().message)};
  }
  pending_[hit.zone] = submitted->task.id;
  return {AllergenOutcome::Submitted, submitted->task.id, {}};
}

void AllergenTasks::on_task_changed(const TaskRecord& record) {
  if (!is_final(record.task.state)) return;
  auto it = pending_.find(record.task.zone);
  if (it != pending_.end() && it->second == record.task.id) pending_.erase(it);
}

}  // namespace roboclean
