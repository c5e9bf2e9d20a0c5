// How a robot agent prices a task in the contract net (docs/architecture.md, "The contract net").
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agents/estimates.hpp"
#include "agents/task.hpp"
#include "base/result.hpp"

namespace roboclean {

// Battery figures a strategy may plan with, in percent per step (the simulator's D7 defaults).
struct BatteryModel {
  double drain_per_travel_step = 100.0 / (4.0 * 3600);
  double drain_per_clean_step = 100.0 / (2.0 * 3600);
  double charge_per_step = 100.0 / (2.5 * 3600);
  double reserve = 15.0;  // never plan below this
};

// One task already on the robot's list, as the strategy sees it.
struct QueuedWork {
  Task task;
  int64_t out = 0;    // base -> zone's first free cell
  int64_t clean = 0;  // time to sweep the zone
  int64_t back = 0;   // zone -> base
  bool running = false;
  int64_t elapsed = 0;  // steps since it started, when running
};

struct BidContext {
  const Task* task = nullptr;
  Estimate estimate;      // MoveTime from the robot's position, and CleanTime
  int64_t out = 0;        // base -> zone part of MoveTime
  bool available = true;  // online, no error, in service
  const std::vector<QueuedWork>* queue = nullptr;  // unfinished tasks in execution order
  double charge = 100.0;                           // percent
  bool docked = true;
  int64_t steps_to_deadline = 0;  // from now; negative when already late
  int64_t step_ms = 1000;
  const BatteryModel* battery = nullptr;
};

/// Prices a task for one robot. nullopt is a refusal (the paper's infinity).
class BidStrategy {
 public:
  virtual ~BidStrategy() = default;
  virtual std::string_view name() const = 0;
  virtual std::optional<double> bid(const BidContext& context) const = 0;
  /// What the robot's whole plan would cost with the task in its place, in the bid's units: the
  /// same for every task of one plan, so that two robots' plans can be compared (exchanges).
  /// A bid prices only what the task adds; by default the two are the same.
  virtual std::optional<double> plan_cost(const BidContext& context) const { return bid(context); }
  /// Whether the allocator re-auctions allocated tasks that have not started (recontracting).
  virtual bool recontracts() const { return false; }
};

// "paper": exactly the paper's bid, (MoveTime + CleanTime) x AllocatedTasks.
std::unique_ptr<BidStrategy> make_paper_strategy();
// "finish_time": when the robot would finish this task, counting the work queued ahead of it,
// the returns to base between zones and the recharging the battery needs.
std::unique_ptr<BidStrategy> make_finish_time_strategy();
// "deadline": when the robot would finish all its work with this task in its place (so a robot
// that is already loaded bids high), plus four times the lateness the award would cause to this
// task and to the tasks it pushes back.
std::unique_ptr<BidStrategy> make_deadline_strategy();
// "recontract": the "deadline" bid, and while no new task waits the allocator re-auctions every
// allocated task that has not started; a robot that bids strictly less than the holder takes it
// over. The greedy one-pass auction cannot undo an early award that later tasks make a poor one.
std::unique_ptr<BidStrategy> make_recontract_strategy();

// Without a `strategy` key: the best on `roboclean bench urgent` with preemption on, on seeds
// it was chosen on and on held-out ones (docs/allocation.md). "paper" reproduces the paper.
inline constexpr const char* kDefaultStrategy = "recontract";

std::vector<std::string> strategy_names();
Result<std::unique_ptr<BidStrategy>> make_strategy(std::string_view name);

}  // namespace roboclean
