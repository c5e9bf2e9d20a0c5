#include "daemon/service/standby_fleet.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace roboclean::service {

StandbyFleet::StandbyFleet(Executor& executor, RobotBackend& backend, Duration poll_interval,
                           std::vector<Zone> zones, std::shared_ptr<const Grid> grid)
    : executor_(executor),
      backend_(backend),
      poll_interval_(poll_interval),
      zones_(std::move(zones)),
      grid_(std::move(grid)) {}

StandbyFleet::~StandbyFleet() {
  *alive_ = false;
  executor_.cancel(timer_);
}

void StandbyFleet::start() {
  std::weak_ptr<bool> alive = alive_;
  backend_.discover([this, alive](Result<std::vector<RobotInfo>> found) {
    if (alive.expired()) return;
    if (found) {
      for (const auto& info : *found) {
        RobotView& v = robots_[info.id];
        v.id = info.id;
        v.name = info.name;
        v.model = info.model;
      }
    }
    poll_all();
  });
}

void StandbyFleet::poll_all() {
  std::weak_ptr<bool> alive = alive_;
  for (auto& [id, view] : robots_) {
    backend_.query_status(id, [this, alive, robot = id](Result<RobotStatus> status) {
      if (alive.expired()) return;
      RobotView& v = robots_[robot];
      bool changed;
      if (status) {
        changed = !v.status || v.status->state != status->state ||
                  v.status->action != status->action || v.status->charge != status->charge ||
                  v.status->docked != status->docked || !v.last_error.empty();
        v.status = *status;
        v.last_error.clear();
      } else {
        changed = v.last_error != status.error().message;
        v.last_error = status.error().message;
      }
      if (changed) {
        for (auto* o : observers_)
          o->on_robot_changed(v);
      }
    });
  }
  timer_ = executor_.schedule_after(poll_interval_, [this, alive] {
    if (!alive.expired()) poll_all();
  });
}

void StandbyFleet::notify_task(const TaskRecord& r) {
  for (auto* o : observers_)
    o->on_task_changed(r);
}

Result<TaskRecord> StandbyFleet::submit(const TaskRequest& request) {
  if (find_zone(zones_, std::to_string(request.zone)) == nullptr) {
    return fail(Errc::NotFound, fmt::format("no zone {}", request.zone));
  }
  TaskId id = request.id.value_or(next_id_);
  if (tasks_.contains(id)) return fail(Errc::Invalid, fmt::format("task {} exists", id));
  next_id_ = std::max(next_id_, id + 1);
  TaskRecord r;
  r.task = Task{id,         request.zone,     request.deadline, request.priority, request.origin,
                ++arrival_, TaskState::Queued};
  r.submitted = executor_.now();
  r.note = request.note;
  tasks_[id] = r;
  notify_task(r);
  return r;
}

Result<void> StandbyFleet::cancel(TaskId id) {
  auto it = tasks_.find(id);
  if (it == tasks_.end()) return fail(Errc::NotFound, fmt::format("no task {}", id));
  if (is_final(it->second.task.state)) {
    return fail(Errc::Rejected,
                fmt::format("task {} is already {}", id, to_string(it->second.task.state)));
  }
  it->second.task.state = TaskState::Cancelled;
  it->second.finished = executor_.now();
  notify_task(it->second);
  return {};
}

std::vector<TaskRecord> StandbyFleet::tasks() const {
  std::vector<TaskRecord> out;
  for (const auto& [id, r] : tasks_)
    out.push_back(r);
  return out;
}

std::optional<TaskRecord> StandbyFleet::task(TaskId id) const {
  auto it = tasks_.find(id);
  return it != tasks_.end() ? std::optional(it->second) : std::nullopt;
}

std::vector<RobotView> StandbyFleet::robots() const {
  std::vector<RobotView> out;
  for (const auto& [id, v] : robots_)
    out.push_back(v);
  return out;
}

Result<void> StandbyFleet::add_zone(const Zone& zone) {
  if (grid_) {
    if (auto ok = validate_zone(zone, *grid_); !ok) return ok;
  } else if (zone.rect.area() == 0) {
    return fail(Errc::Invalid, "zone is empty: X1 must exceed X and Y1 must exceed Y");
  }
  auto it =
      std::find_if(zones_.begin(), zones_.end(), [&](const Zone& z) { return z.id == zone.id; });
  if (it != zones_.end()) {
    *it = zone;
  } else {
    zones_.push_back(zone);
  }
  for (auto* o : observers_)
    o->on_zones_changed();
  return {};
}

Result<void> StandbyFleet::remove_zone(ZoneId id) {
  auto it = std::find_if(zones_.begin(), zones_.end(), [&](const Zone& z) { return z.id == id; });
  if (it == zones_.end()) return fail(Errc::NotFound, fmt::format("no zone {}", id));
  for (const auto& [tid, r] : tasks_) {
    if (r.task.zone == id && !is_final(r.task.state)) {
      return fail(Errc::Rejected, fmt::format("zone {} has unfinished task {}", id, tid));
    }
  }
  zones_.erase(it);
  for (auto* o : observers_)
    o->on_zones_changed();
  return {};
}

void StandbyFleet::remove_observer(FleetObserver* observer) {
  std::erase(observers_, observer);
}

}  // namespace roboclean::service
