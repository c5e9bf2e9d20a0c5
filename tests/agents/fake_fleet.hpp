// An in-memory FleetControl for tests of code that submits tasks.
#pragma once

#include <algorithm>
#include <map>
#include <vector>

#include "agents/fleet.hpp"

namespace roboclean::testing {

class FakeFleet final : public FleetControl {
 public:
  std::vector<Zone> zone_list;
  std::vector<TaskRequest> submitted;
  std::map<TaskId, TaskRecord> records;
  std::vector<FleetObserver*> observers;

  Result<TaskRecord> submit(const TaskRequest& r) override {
    bool known = std::any_of(zone_list.begin(), zone_list.end(),
                             [&](const Zone& z) { return z.id == r.zone; });
    if (!known) return fail(Errc::NotFound, "unknown zone " + std::to_string(r.zone));
    submitted.push_back(r);
    TaskRecord rec;
    rec.task = Task{next_id_++, r.zone,           r.deadline,       r.priority,
                    r.origin,   submitted.size(), TaskState::Queued};
    rec.note = r.note;
    records[rec.task.id] = rec;
    return rec;
  }
  std::vector<TaskRecord> restored;
  Result<TaskRecord> restore(const TaskRecord& saved) override {
    restored.push_back(saved);
    records[saved.task.id] = saved;
    return saved;
  }
  // Moves a task to `state` and tells the observers, as the allocator would.
  void change(TaskId id, TaskState state) {
    records[id].task.state = state;
    for (auto* o : observers)
      o->on_task_changed(records[id]);
  }
  void forget(TaskId id) override { records.erase(id); }
  Result<void> cancel(TaskId id) override {
    change(id, TaskState::Cancelled);
    return {};
  }
  std::vector<TaskRecord> tasks() const override {
    std::vector<TaskRecord> out;
    for (const auto& [id, r] : records)
      out.push_back(r);
    return out;
  }
  std::optional<TaskRecord> task(TaskId id) const override {
    auto it = records.find(id);
    if (it == records.end()) return std::nullopt;
    return it->second;
  }
  std::vector<RobotView> robots() const override { return {}; }
  FleetCounts counts() const override {
    FleetCounts c;
    for (const auto& [id, r] : records) {
      if (!is_final(r.task.state)) ++c.open_tasks[r.task.state];
    }
    return c;
  }
  std::vector<Zone> zones() const override { return zone_list; }
  Result<void> add_zone(const Zone& z) override {
    zone_list.push_back(z);
    return {};
  }
  Result<void> remove_zone(ZoneId) override { return fail(Errc::Unsupported, "fake"); }
  Result<TaskRecord> update_task(TaskId, std::optional<int32_t>,
                                 std::optional<TimePoint>) override {
    return fail(Errc::Unsupported, "fake");
  }
  Result<TaskRecord> set_interruptible(TaskId, bool) override {
    return fail(Errc::Unsupported, "fake");
  }
  void command_robot(RobotId, RobotCommand, const std::string&,
                     std::function<void(Result<void>)> done) override {
    done(fail(Errc::Unsupported, "fake"));
  }
  void keep_out_of_service(RobotId, const std::string&) override {}
  std::vector<AuctionRecord> recent_auctions(size_t) const override { return {}; }
  void add_observer(FleetObserver* o) override { observers.push_back(o); }
  void remove_observer(FleetObserver* o) override { std::erase(observers, o); }

 private:
  TaskId next_id_ = 100;
};

}  // namespace roboclean::testing
