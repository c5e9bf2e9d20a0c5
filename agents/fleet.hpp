// What the daemon sees of the agents: the operator's view of robots, zones, tasks and auctions.
// The allocator agent implements it; the control API, the CLI and persistence use it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agents/robot_status.hpp"
#include "agents/task.hpp"
#include "agents/zone.hpp"
#include "base/result.hpp"
#include "base/time.hpp"

namespace roboclean {

struct TaskRequest {
  ZoneId zone = 0;
  TimePoint deadline{};
  int32_t priority = 1;
  TaskOrigin origin = TaskOrigin::Operator;
  std::optional<TaskId> id;  // given when restoring persisted tasks; otherwise assigned
  std::string note;          // free text: who asked, the phrase heard, the allergen seen
  std::optional<RobotId> robot = std::nullopt;  // only this robot may take it ("robot 2, clean line 2")
};

struct TaskRecord {
  Task task;
  std::optional<RobotId> manager;  // the robot agent responsible for the task
  std::optional<RobotId> robot;    // the robot that holds it (allocated or running)
  TimePoint submitted{};
  std::optional<TimePoint> started;
  std::optional<TimePoint> finished;
  int32_t auctions = 0;  // how many times it was announced
  std::string note;
  std::optional<RobotId> requested;  // TaskRequest::robot (not stored: lost on a restart)
};

enum class AgentState : uint8_t { Allocated, Unallocated };

struct RobotView {
  RobotId id = 0;
  std::string name;
  std::string model;
  AgentState agent = AgentState::Unallocated;
  std::optional<RobotStatus> status;  // last polled state; nullopt when never reached
  std::string last_error;             // why the last poll or command failed
  std::vector<TaskId> tasks;          // in execution order; the first may be running
  std::optional<TaskId> running;
  bool checking = false;  // what the robot does is being checked (a restart, a lost link)
};

struct Bid {
  RobotId robot = 0;
  std::optional<double> value;  // nullopt: refused or silent (the paper's infinity)
};

struct AuctionRecord {
  uint64_t id = 0;
  TaskId task = 0;
  RobotId manager = 0;
  TimePoint opened{};
  TimePoint closed{};
  std::vector<Bid> bids;
  std::optional<RobotId> winner;   // who holds the task after the auction
  std::optional<RobotId> held_by;  // a re-auction (recontracting): who held the task before
};

/// Receives changes as they happen, on the agents' executor.
class FleetObserver {
 public:
  virtual ~FleetObserver() = default;
  virtual void on_task_changed(const TaskRecord& /*task*/) {}
  virtual void on_auction_closed(const AuctionRecord& /*auction*/) {}
  virtual void on_robot_changed(const RobotView& /*robot*/) {}
  virtual void on_zones_changed() {}
};

/// Operator control of the fleet. Every call must be made on the agents' executor.
class FleetControl {
 public:
  virtual ~FleetControl() = default;

  /// Queues a task; fails with Errc::NotFound for an unknown zone.
  virtual Result<TaskRecord> submit(const TaskRequest& request) = 0;
  /// Brings back a task persisted before a restart, with its id. A task that was allocated or
  /// running stays with its robot until that robot's state has been checked (adopted when it is
  /// still cleaning the zone, re-queued otherwise); the rest are queued again.
  virtual Result<TaskRecord> restore(const TaskRecord& saved) = 0;
  /// Cancels a task; a robot running it is stopped and sent home.
  virtual Result<void> cancel(TaskId id) = 0;
  /// Drops a finished task from memory (it has been stored); unfinished tasks stay.
  virtual void forget(TaskId id) = 0;
  virtual std::vector<TaskRecord> tasks() const = 0;
  virtual std::optional<TaskRecord> task(TaskId id) const = 0;
  virtual std::vector<RobotView> robots() const = 0;
  virtual std::vector<Zone> zones() const = 0;
  /// Adds or replaces a zone (validated against the factory map).
  virtual Result<void> add_zone(const Zone& zone) = 0;
  /// Removes a zone; fails with Errc::Rejected while unfinished tasks use it.
  virtual Result<void> remove_zone(ZoneId id) = 0;
  /// The most recent auctions, newest last.
  virtual std::vector<AuctionRecord> recent_auctions(size_t limit) const = 0;
  virtual void add_observer(FleetObserver* observer) = 0;
  virtual void remove_observer(FleetObserver* observer) = 0;
};

}  // namespace roboclean
