// One robot agent per robot (paper 2.2): polls its robot, bids, runs its tasks in allocation
// order, and manages the auctions of the tasks the allocator gives it.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agents/bid_strategy.hpp"
#include "agents/bus.hpp"
#include "agents/fleet.hpp"
#include "agents/robot_backend.hpp"
#include "base/executor.hpp"

namespace roboclean {

enum class TieBreak : uint8_t { LowestRobotId, Random };

struct AgentConfig {
  Duration poll_interval = std::chrono::seconds(1);
  Duration bid_timeout = std::chrono::seconds(2);
  Duration step = std::chrono::seconds(1);  // what one estimate step is in factory time
  int32_t offline_after_failures = 3;       // failed polls before a robot counts as offline
  // How long a run whose robot cannot be reached (a lost link, or a restart of robocleand) is
  // left with that robot before it is presumed over and the task re-queued. A lost link does
  // not stop a robot, so until then no other robot is sent to the task. Two hours: a Botvac's
  // longest run on one charge.
  Duration lost_run_hold = std::chrono::hours(2);
  TieBreak tie_break = TieBreak::LowestRobotId;
  BatteryModel battery;
  PreemptPolicy preempt;
};

/// What a robot agent needs from the allocator that hosts it (same process, same executor).
class AgentHost {
 public:
  virtual ~AgentHost() = default;
  virtual const Zone* find_zone(ZoneId id) const = 0;
  virtual const TaskRecord* find_task(TaskId id) const = 0;
  virtual std::vector<AgentId> participants() const = 0;
  virtual uint64_t random() = 0;
  /// The manager closed an auction.
  virtual void auction_closed(AuctionRecord record) = 0;
  /// A contractor started (or restarted) a task on its robot.
  virtual void task_started(TaskId task, RobotId robot) = 0;
  /// A contractor stopped a running task for urgent work; it keeps the task, @p swept cells of
  /// the zone's sweep done.
  virtual void task_suspended(TaskId task, RobotId robot, int32_t swept) = 0;
  /// The manager learnt that a task was done, or must be advertised again.
  virtual void task_finished(TaskId task, RobotId robot, bool done, const std::string& reason) = 0;
  /// Something the operator sees about this robot changed.
  virtual void robot_changed(RobotId robot) = 0;
  /// Whether awards may still change (auctions and re-auctions under way): routine work waits
  /// to start until they settle, so that recontracting can still move it.
  virtual bool settling() const { return false; }
};

class RobotAgent {
 public:
  RobotAgent(RobotInfo info, Executor& executor, RobotBackend& backend, Bus& bus,
             const BidStrategy& strategy, const AgentConfig& config, AgentHost& host);
  ~RobotAgent();
  RobotAgent(const RobotAgent&) = delete;
  RobotAgent& operator=(const RobotAgent&) = delete;

  RobotId id() const { return info_.id; }
  bool online() const { return state_ == AgentState::Allocated; }  // as view().online
  // Starts polling the robot (the allocator found it online).
  void activate();
  // The robot pushed a new state: poll at once rather than at the next interval.
  void poll_now();
  // Manager role: announce a task this agent manages.
  void announce(TaskId task, uint64_t auction_id);
  // Manager role, recontracting: ask whether the task, held by @p holder, and one of
  // @p candidates (held by other robots) would both be done sooner swapped.
  void announce_exchange(TaskId task, uint64_t auction_id, RobotId holder,
                         std::vector<TaskId> candidates);
  // The task was cancelled: drop it, stopping the robot if it is running it.
  void withdraw(TaskId task);
  // A re-auction moved the task to another robot: drop it unless the robot is running or
  // starting it (then it stays here and the move is off).
  bool release(TaskId task);
  // Whether release(task) would let it go.
  bool releasable(TaskId task) const;
  // The daemon is stopping: optionally send a robot that is out home.
  void shutdown(bool send_home);
  // After a restart: tasks the store gave this robot. A task that was running (or maybe being
  // started) is checked against what the robot reports before anything else is done with it:
  // still cleaning that zone → it stays running here; otherwise it is re-queued.
  void adopt(TaskId task, bool was_running);

  // An operator's command (FleetControl::command_robot); @p done runs on the executor.
  void command(RobotCommand command, const std::string& actor,
               std::function<void(Result<void>)> done);

  RobotView view() const;
  bool available() const;
  // Whether a task this robot holds and has not begun would miss its deadline behind the work
  // ahead of it here (the finish-time plan).
  bool late_here(TaskId task);
  size_t task_count() const { return tasks_.size(); }
  // The awards have settled: start the first task if the robot is free.
  void start_if_free() { try_start(); }

 private:
  struct Auction {
    uint64_t id = 0;
    TaskId task = 0;
    std::vector<AgentId> expected;            // ascending ids
    std::vector<std::optional<double>> bids;  // parallel to `expected`
    std::vector<char> replied;
    size_t reply_count = 0;
    Executor::TimerId timer = 0;
    TimePoint opened{};
    // An exchange: the holder's prices and those of each candidate's own robot, per candidate.
    std::vector<TaskId> candidates;
    RobotId holder = 0;
    std::vector<ExchangePrice> held, taken;
    std::vector<RobotId> takers;
  };

  void on_message(const Message& m);
  void on_cfp(const Message& m);
  void on_accept(const Message& m);
  void on_reply(const Message& m);
  void on_cfp_exchange(const Message& m);
  void add_exchange_prices(Auction& a, const Message& m);
  void close_exchange(Auction a);
  std::optional<double> price(const TaskRecord& task, std::optional<TaskId> without);
  std::optional<double> urgent_bid(const BidContext& context, const Zone& zone);
  bool keeps_deadline(TaskId task, double urgent_done);
  std::optional<TaskId> suspendable_run(const Task& urgent) const;
  void suspend_running(TaskId urgent);
  void close_auction(uint64_t auction_id);
  Auction& open_auction(TaskId task, uint64_t auction_id);
  Message auction_message(Performative performative, uint64_t auction_id, TaskId task,
                          AgentId receiver) const;
  AuctionRecord record_of(const Auction& a) const;
  void poll();
  void on_status(Result<RobotStatus> status, uint64_t seq);
  void check_running(const RobotStatus& s);
  void begin_check();
  void reconcile(const RobotStatus& s);
  void requeue_unconfirmed(std::optional<TaskId> keep, const std::string& why);
  void give_up_check();
  void stop_robot();
  std::optional<TaskId> task_on_zone(ZoneId zone) const;
  void try_start();
  void finish_running(bool done, const std::string& reason);
  void hand_back_all(const std::string& reason);
  void go_offline(const std::string& reason);
  void stop_where_it_is(std::function<void(Result<void>)> done);
  void set_error(ErrorSource source, std::string message);
  void clear_error(ErrorSource source);
  void report_to_manager(TaskId task, bool done, const std::string& reason);
  void tell_allocator(Performative performative, std::string reason = {});
  void insert_task(TaskId task);
  BidContext bid_context(const Task& task, Estimate estimate);
  const std::vector<QueuedWork>& work();
  int64_t steps_in(Duration d) const;

  RobotInfo info_;
  Executor& executor_;
  RobotBackend& backend_;
  Bus& bus_;
  const BidStrategy& strategy_;
  const AgentConfig& config_;
  AgentHost& host_;

  AgentState state_ = AgentState::Unallocated;
  bool active_ = false;
  std::optional<RobotStatus> status_;
  std::string last_error_;
  ErrorSource error_source_ = ErrorSource::None;
  TimePoint error_at_{};
  bool out_of_service_ = false;  // an operator took it out: no work until returned
  bool held_ = false;            // an operator stopped or recalled it: no work until docked
  int32_t failed_polls_ = 0;
  Executor::TimerId poll_timer_ = 0;
  bool poll_in_flight_ = false;  // at most one: a slow backend gets no queue of stale polls
  bool poll_again_ = false;      // the robot pushed a change while a poll was in flight
  uint64_t polls_sent_ = 0;

  std::vector<TaskId> tasks_;  // execution order; tasks_[0] is the running one when running_
  std::optional<TaskId> running_;
  SteadyTime run_started_{};
  bool run_seen_busy_ = false;
  bool command_in_flight_ = false;
  // What the robot does is not known for sure (a lost link, an ambiguous start, a restart):
  // the first status from a poll sent after `check_after_poll_` reconciles the task list.
  bool checking_ = false;
  uint64_t check_after_poll_ = 0;
  std::optional<TaskId> maybe_started_;  // a start command whose outcome is unknown
  bool stop_owed_ = false;               // a stop that did not reach the robot
  Executor::TimerId hold_timer_ = 0;
  uint64_t epoch_ = 0;  // bumps when the task list is reset, to ignore stale command replies
  std::vector<QueuedWork> work_;  // tasks_ as the strategy sees them; rebuilt when tasks_ change
  bool work_dirty_ = true;

  std::map<uint64_t, Auction> auctions_;     // the auctions this agent manages, by id
  std::map<TaskId, TaskId> preempt_offers_;  // urgent task bid for -> the run its award suspends
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace roboclean
