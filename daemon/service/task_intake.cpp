#include "daemon/service/task_intake.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "daemon/api/json.hpp"

namespace roboclean::service {

TaskIntake::TaskIntake(Executor& executor, FleetControl& fleet, store::Store& store,
                       api::Metrics& metrics)
    : executor_(executor), fleet_(fleet), store_(store), metrics_(metrics), log_(logger("fleet")) {}

Result<void> TaskIntake::init() {
  auto max = store_.max_task_id();
  if (!max) return std::unexpected(max.error());
  last_id_ = *max;
  return {};
}

Result<TaskRecord> TaskIntake::submit(TaskRequest request, const std::string& client) {
  // The store first, then the fleet: a write the store refuses (a full disk: Errc::Offline, a
  // 503) leaves the task nowhere, so memory and store agree and the caller may retry.
  auto zones = fleet_.zones();
  if (std::none_of(zones.begin(), zones.end(), [&](const Zone& z) { return z.id == request.zone; }))
    return fail(Errc::NotFound, fmt::format("zone {}: no such zone", request.zone));
  if (!request.id) request.id = last_id_ + 1;
  if (auto old = store_.task(*request.id); fleet_.task(*request.id) || (old && *old))
    return fail(Errc::Invalid, fmt::format("task {}: a task with this id exists", *request.id));
  TaskRecord pending;
  pending.task =
      Task{*request.id, request.zone, request.deadline, request.priority, request.origin};
  pending.task.state = TaskState::Queued;
  pending.submitted = executor_.now();
  pending.note = request.note;
  pending.requested = request.robot;
  if (auto saved = store_.save_task(pending, executor_.now(), store::Sync::Durable); !saved) {
    log_->error("task {} not stored, so refused: {}", pending.task.id, saved.error().message);
    return fail(saved.error().code, "the task could not be stored: " + saved.error().message);
  }
  last_id_ = std::max(last_id_, *request.id);
  // Who asked and the zone as it is now: the hygiene record keeps them even when the zone
  // changes later. Not fatal: the task itself is stored.
  store::TaskRequestInfo info{client, {}};
  for (const Zone& z : zones)
    if (z.id == request.zone) info.zone = z;
  if (auto ok = store_.save_task_request(*request.id, info); !ok)
    log_->warn("task {}: its requester was not stored: {}", *request.id, ok.error().message);
  auto record = fleet_.submit(request);  // its observer stores the record again, with arrival
  if (!record) {
    pending.task.state = TaskState::Failed;
    pending.finished = executor_.now();
    pending.note += (pending.note.empty() ? "" : "; ") + record.error().message;
    (void)store_.save_task(pending, executor_.now(), store::Sync::Normal);
    return record;
  }
  metrics_.task_submitted(record->task.origin);
  log_->info("task {} accepted: zone {}, priority {}, deadline {}, from {}", record->task.id,
             record->task.zone, record->task.priority, api::format_time(record->task.deadline),
             to_string(record->task.origin));
  return record;
}

Result<size_t> TaskIntake::restore() {
  store::TaskFilter filter;
  filter.unfinished_only = true;
  filter.limit = 1'000'000;
  auto open = store_.tasks(filter);
  if (!open) return std::unexpected(open.error());
  std::sort(open->begin(), open->end(), [](const TaskRecord& a, const TaskRecord& b) {
    return a.task.arrival < b.task.arrival;
  });
  size_t restored = 0;
  for (TaskRecord& old : *open) {
    auto again = fleet_.restore(old);
    if (!again) {
      // The zone went away while we were down: the task cannot run, so it fails visibly.
      log_->error("task {} cannot be restored: {}", old.task.id, again.error().message);
      old.task.state = TaskState::Failed;
      old.finished = executor_.now();
      old.note += (old.note.empty() ? "" : "; ") + again.error().message;
      if (auto ok = store_.save_task(old, executor_.now(), store::Sync::Durable); !ok)
        return std::unexpected(ok.error());
      continue;
    }
    if (auto ok = store_.save_task(*again, executor_.now(), store::Sync::Normal); !ok) {
      return std::unexpected(ok.error());
    }
    ++restored;
  }
  return restored;
}

Result<store::AllergenAlert> TaskIntake::record_alert(const nir::AllergenHit& hit,
                                                      std::optional<TaskId> task,
                                                      std::string evidence) {
  metrics_.allergen_hit();
  store::AllergenAlert alert;
  alert.at = hit.time;
  alert.sensor = hit.sensor;
  alert.allergen = hit.material;
  alert.confidence = hit.score;
  alert.robot = hit.robot;
  alert.zone = hit.zone;
  alert.task = task;
  alert.evidence = std::move(evidence);
  alert.has_evidence = !alert.evidence.empty();
  auto id = store_.add_alert(alert);
  if (!id) return std::unexpected(id.error());
  alert.id = *id;
  log_->warn("allergen alert {}: {} ({:.2f}) from sensor {}, zone {}, task {}", alert.id,
             alert.allergen, alert.confidence, alert.sensor,
             alert.zone ? std::to_string(*alert.zone) : "unknown",
             alert.task ? std::to_string(*alert.task) : "none");
  return alert;
}

}  // namespace roboclean::service
