#include "agents/allergen_tasks.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace roboclean {

AllergenTasks::AllergenTasks(FleetControl& fleet, AllergenTaskConfig config, Submit submit,
                             Containment containment)
    : fleet_(fleet),
      config_(config),
      submit_(std::move(submit)),
      containment_(std::move(containment)) {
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
      contain(it->second, hit);  // another cell of the same spill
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
  contain(submitted->task.id, hit);
  return {AllergenOutcome::Submitted, submitted->task.id, {}};
}

void AllergenTasks::contain(TaskId task, const AllergenSighting& hit) {
  if (!hit.cell || !containment_.hold) return;
  std::vector<Cell>& cells = held_[task];
  if (std::find(cells.begin(), cells.end(), *hit.cell) != cells.end()) return;
  cells.push_back(*hit.cell);
  containment_.hold(task, cells);
}

void AllergenTasks::on_task_changed(const TaskRecord& record) {
  if (!is_final(record.task.state)) return;
  if (held_.erase(record.task.id) != 0 && containment_.release) {
    containment_.release(record.task.id);
  }
  auto it = pending_.find(record.task.zone);
  if (it != pending_.end() && it->second == record.task.id) pending_.erase(it);
}

}  // namespace roboclean
