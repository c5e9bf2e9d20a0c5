// What the daemon sees of the agents: the operator's view of robots, zones, tasks and auctions.
// The allocator agent implements it; the control API, the CLI and persistence use it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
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
  // Only this robot may take it ("robot 2, clean line 2").
  std::optional<RobotId> robot = std::nullopt;
  bool interruptible = true;
};

struct TaskRecord {
  Task task;
  std::optional<RobotId> manager;  // the robot agent responsible for the task
  std::optional<RobotId> robot;    // the robot that holds it (allocated or running)
  TimePoint submitted{};
  std::optional<TimePoint> started;
  std::optional<TimePoint> finished;
  int32_t auctions = 0;     // how many times it was announced
  int32_t suspensions = 0;  // how often urgent work stopped it
  int32_t swept = 0;        // cells of its zone's sweep done when it was last suspended
  std::string note;
  std::optional<RobotId> requested;  // TaskRequest::robot (stored: it survives a restart)
};

enum class AgentState : uint8_t { Allocated, Unallocated };

// What an operator can tell one robot to do (docs/operating.md says what each one means).
enum class RobotCommand : uint8_t {
  Pause,            // the run halts where the robot is and stays its own
  Resume,           // a paused run goes on
  Stop,             // the run ends; its task goes back; the robot waits where it is
  SendToBase,       // the run ends; its task goes back; the robot drives home
  FindMe,           // the robot beeps
  OutOfService,     // all its tasks go back; it goes home and takes no work
  ReturnToService,  // it takes work again
  BinEmptied,       // someone emptied its dust bin: the bin-full alert is cleared
};

const char* to_string(RobotCommand command);
std::optional<RobotCommand> robot_command_from(std::string_view name);

enum class ErrorSource : uint8_t { None, Poll, Command };

struct RobotView {
  RobotId id = 0;
  std::string name;
  std::string model;
  AgentState agent = AgentState::Unallocated;
  std::optional<RobotStatus> status;  // last polled state; nullopt when never reached
  bool online = false;                // the agent hears from the robot (AgentState::Allocated)
  bool in_service = true;             // false: taken out of service by an operator
  bool held = false;                  // stopped by an operator: no new work until sent home
  std::string last_error;             // why the last poll or command failed; cleared on recovery
  ErrorSource last_error_source = ErrorSource::None;
  std::optional<TimePoint> last_error_at;
  std::vector<TaskId> tasks;  // in execution order; the first may be running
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
  // An exchange (recontracting): the winner's task that the holder took in return.
  std::optional<TaskId> exchanged_for;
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

// What a status poll needs, counted where the robots and tasks are rather than copied out.
struct FleetCounts {
  size_t robots = 0;
  size_t online = 0;
  std::map<TaskState, int64_t> open_tasks;  // by state; finished tasks are the store's to count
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
  /// Changes the priority and/or deadline of a task that has not started; it is auctioned
  /// again. Fails with Errc::Rejected once it runs (or while its auction is open, for a moment).
  virtual Result<TaskRecord> update_task(TaskId id, std::optional<int32_t> priority,
                                         std::optional<TimePoint> deadline) = 0;
  /// Whether urgent work may suspend the task (any open task; the default is true).
  virtual Result<TaskRecord> set_interruptible(TaskId id, bool interruptible) = 0;
  /// Cancels a task; a robot running it is stopped and sent home.
  virtual Result<void> cancel(TaskId id) = 0;
  /// Drops a finished task from memory (it has been stored); unfinished tasks stay.
  virtual void forget(TaskId id) = 0;
  virtual std::vector<TaskRecord> tasks() const = 0;
  virtual std::optional<TaskRecord> task(TaskId id) const = 0;
  virtual std::vector<RobotView> robots() const = 0;
  /// The robots online and the open tasks by state, without a copy of each.
  virtual FleetCounts counts() const = 0;
  virtual std::vector<Zone> zones() const = 0;
  /// Adds or replaces a zone (validated against the factory map).
  virtual Result<void> add_zone(const Zone& zone) = 0;
  /// Removes a zone; fails with Errc::Rejected while unfinished tasks use it.
  virtual Result<void> remove_zone(ZoneId id) = 0;
  /// Tells a robot what to do; @p done runs on the executor with the outcome (a robot that is
  /// unknown fails with Errc::NotFound at once). @p actor is who asked, for the record.
  virtual void command_robot(RobotId robot, RobotCommand command, const std::string& actor,
                             std::function<void(Result<void>)> done) = 0;
  /// Takes @p robot out of service as soon as its agent exists (at once when it does): the marks
  /// an operator left before a restart, for robots that are discovered only after it.
  virtual void keep_out_of_service(RobotId robot, const std::string& actor) = 0;
  /// The most recent auctions, newest last.
  virtual std::vector<AuctionRecord> recent_auctions(size_t limit) const = 0;
  virtual void add_observer(FleetObserver* observer) = 0;
  virtual void remove_observer(FleetObserver* observer) = 0;
};

}  // namespace roboclean
