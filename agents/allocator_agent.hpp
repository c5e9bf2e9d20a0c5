// The allocator agent (paper 2.2): gives every robot that comes online a robot agent, keeps the
// task queue, picks a manager at random for each new task and runs one auction at a time in
// queue order. It is the FleetControl the daemon talks to.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>
#include <vector>

#include "agents/bid_strategy.hpp"
#include "agents/bus.hpp"
#include "agents/fleet.hpp"
#include "agents/robot_agent.hpp"
#include "agents/robot_backend.hpp"
#include "base/executor.hpp"

namespace roboclean {

struct AllocatorConfig {
  AgentConfig agent;
  uint64_t seed = 1;
  Duration discover_interval = std::chrono::seconds(30);  // look for new robots
  // Tasks no robot bid for are announced again when a robot becomes available, and at least
  // this often: a robot may refuse for a reason that passes without a notice (its battery).
  Duration parked_retry = std::chrono::seconds(60);
  // A task handed back again and again (a robot that keeps refusing its start, say) waits
  // longer each time (1 s, 2 s, 4 s ... up to a minute) and fails, with the last reason, after
  // this many hand-backs, rather than being auctioned in a tight loop forever.
  int32_t max_handbacks = 20;
  size_t auction_log_size = 1000;
  // Recontracting: how long routine work may wait to start while awards still change.
  Duration settle_limit = std::chrono::seconds(5);
  const Grid* grid = nullptr;  // when set, zones are validated against the factory map
};

class AllocatorAgent final : public FleetControl, private AgentHost {
 public:
  AllocatorAgent(Executor& executor, RobotBackend& backend, Bus& bus,
                 std::unique_ptr<BidStrategy> strategy, AllocatorConfig config,
                 std::vector<Zone> zones);
  ~AllocatorAgent() override;
  AllocatorAgent(const AllocatorAgent&) = delete;
  AllocatorAgent& operator=(const AllocatorAgent&) = delete;

  // Discovers the robots and starts their agents; tasks may be submitted before.
  void start();
  // Stops polling; sends robots home when asked.
  void shutdown(bool send_robots_home);
  const BidStrategy& strategy() const { return *strategy_; }
  uint64_t auctions_held() const { return next_auction_ - 1; }

  // FleetControl
  Result<TaskRecord> submit(const TaskRequest& request) override;
  Result<TaskRecord> restore(const TaskRecord& saved) override;
  Result<void> cancel(TaskId id) override;
  Result<TaskRecord> set_interruptible(TaskId id, bool interruptible) override;
  Result<TaskRecord> update_task(TaskId id, std::optional<int32_t> priority,
                                 std::optional<TimePoint> deadline) override;
  void forget(TaskId id) override;
  std::vector<TaskRecord> tasks() const override;
  std::optional<TaskRecord> task(TaskId id) const override;
  std::vector<RobotView> robots() const override;
  FleetCounts counts() const override;
  std::vector<Zone> zones() const override;
  Result<void> add_zone(const Zone& zone) override;
  Result<void> remove_zone(ZoneId id) override;
  void command_robot(RobotId robot, RobotCommand command, const std::string& actor,
                     std::function<void(Result<void>)> done) override;
  void keep_out_of_service(RobotId robot, const std::string& actor) override;
  std::vector<AuctionRecord> recent_auctions(size_t limit) const override;
  void add_observer(FleetObserver* observer) override;
  void remove_observer(FleetObserver* observer) override;

 private:
  // AgentHost
  const Zone* find_zone(ZoneId id) const override;
  const TaskRecord* find_task(TaskId id) const override;
  std::vector<AgentId> participants() const override { return participants_; }
  uint64_t random() override;
  void auction_closed(AuctionRecord record) override;
  void task_started(TaskId task, RobotId robot) override;
  void task_suspended(TaskId task, RobotId robot, int32_t swept) override;
  void task_finished(TaskId task, RobotId robot, bool done, const std::string& reason) override;
  void robot_changed(RobotId robot) override;
  bool settling() const override;

  struct QueueOrder {
    const AllocatorAgent* self;
    bool operator()(TaskId a, TaskId b) const;
  };

  void discover();
  Result<TaskRecord*> add_record(const TaskRequest& request);
  void expire_adoptions();
  void on_message(const Message& m);
  void enqueue(TaskId id);
  void schedule_pump();
  void pump();
  void unpark_all();
  void park(TaskId id);
  void offer_at_risk(std::optional<TaskId> only = std::nullopt);
  bool start_reoffer();
  void reannounce(TaskRecord& r);
  void start_reauction();
  void rearm_reauctions();
  void begin_settling();
  void end_settling();
  void close_reauction(AuctionRecord& record, TaskRecord& r);
  void close_exchange(AuctionRecord& record, TaskRecord& r);
  bool reauctionable(const TaskRecord& r) const;
  std::vector<TaskId> exchange_candidates(const TaskRecord& r) const;
  void set_state(TaskRecord& r, TaskState state);
  void notify_task(const TaskRecord& r);
  RobotAgent* agent(RobotId id);

  Executor& executor_;
  RobotBackend& backend_;
  Bus& bus_;
  std::unique_ptr<BidStrategy> strategy_;
  AllocatorConfig config_;
  std::map<ZoneId, Zone> zones_;
  std::map<RobotId, std::unique_ptr<RobotAgent>> agents_;
  std::vector<AgentId> participants_;  // ascending robot ids
  std::unordered_map<TaskId, TaskRecord> tasks_;
  mutable const Zone* last_zone_ = nullptr;               // find_zone's last answer
  mutable const TaskRecord* last_task_ = nullptr;         // find_task's last answer
  std::set<TaskId, QueueOrder> queue_{QueueOrder{this}};  // waiting for an auction
  std::set<TaskId> parked_;  // no robot could take them; wait for a change in the fleet
  std::optional<TaskId> auctioning_;
  // Recontracting (strategies that ask for it, allocator_recontract.cpp): while the queue is
  // empty, each allocated task that has not started is re-auctioned, or offered for exchange,
  // once per round; another round follows while tasks move.
  std::optional<RobotId> reauction_holder_;  // set while the current auction is a re-auction
  // Held tasks, not begun, that would be late behind their robot's work: offered again once
  // (for every strategy) when a robot becomes free or a task is suspended.
  std::set<TaskId> reoffer_;
  std::set<TaskId> reauctioned_;  // this round's
  int32_t reauction_rounds_ = 0;
  bool reauction_moved_ = false;
  bool exchange_round_ = false;
  bool reauctions_armed_ = false;
  bool pump_scheduled_ = false;
  uint64_t next_auction_ = 1;
  uint64_t arrivals_ = 0;
  TaskId next_task_id_ = 1;
  uint64_t rng_;
  std::deque<AuctionRecord> auction_log_;
  std::vector<FleetObserver*> observers_;
  Executor::TimerId discover_timer_ = 0;
  // Restored tasks that wait for their robot's agent (robots are discovered after a restart).
  std::map<RobotId, std::vector<TaskId>> awaiting_robot_;
  std::map<RobotId, std::string> kept_out_of_service_;  // by whom, for robots not yet discovered
  Executor::TimerId adoption_timer_ = 0;
  Executor::TimerId parked_timer_ = 0;
  Executor::TimerId settle_timer_ = 0;
  std::unordered_map<TaskId, int32_t> handbacks_;
  bool started_ = false;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace roboclean
