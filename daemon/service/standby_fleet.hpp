// A FleetControl that polls the robots and keeps the zones and the task queue, but never
// allocates: the stand-in until the allocator agent (issue 3) is on main. Tasks stay queued.
// TODO(lead, issue 3): robocleand switches to AllocatorAgent in fleet_factory.cpp; this class
// can then serve as a test double or go.
#pragma once

#include <map>
#include <memory>
#include <vector>

#include "agents/executor.hpp"
#include "agents/fleet.hpp"
#include "agents/grid.hpp"
#include "agents/robot_backend.hpp"

namespace roboclean::service {

class StandbyFleet final : public FleetControl {
 public:
  StandbyFleet(Executor& executor, RobotBackend& backend, Duration poll_interval,
               std::vector<Zone> zones, std::shared_ptr<const Grid> grid);
  ~StandbyFleet() override;

  void start();

  Result<TaskRecord> submit(const TaskRequest& request) override;
  Result<void> cancel(TaskId id) override;
  std::vector<TaskRecord> tasks() const override;
  std::optional<TaskRecord> task(TaskId id) const override;
  std::vector<RobotView> robots() const override;
  std::vector<Zone> zones() const override { return zones_; }
  Result<void> add_zone(const Zone& zone) override;
  Result<void> remove_zone(ZoneId id) override;
  std::vector<AuctionRecord> recent_auctions(size_t) const override { return {}; }
  void add_observer(FleetObserver* observer) override { observers_.push_back(observer); }
  void remove_observer(FleetObserver* observer) override;

 private:
  void poll_all();
  void notify_task(const TaskRecord& r);

  Executor& executor_;
  RobotBackend& backend_;
  Duration poll_interval_;
  std::vector<Zone> zones_;
  std::shared_ptr<const Grid> grid_;
  std::map<TaskId, TaskRecord> tasks_;
  std::map<RobotId, RobotView> robots_;
  std::vector<FleetObserver*> observers_;
  TaskId next_id_ = 1;
  uint64_t arrival_ = 0;
  Executor::TimerId timer_ = 0;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace roboclean::service
