// Runs a scenario in virtual time on the simulator and measures what happened.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "agents/fleet.hpp"
#include "daemon/scenario/scenario.hpp"

namespace roboclean::scenario {

enum class Until : uint8_t { AllDone, Allocated, Step };

struct RunOptions {
  Until until = Until::AllDone;
  int64_t step = 0;                          // for Until::Step
  int64_t max_steps = 7 * 24 * 3600;         // give up after this many steps
  std::optional<std::string> strategy;       // overrides the scenario's
  std::optional<bool> preempt;               // overrides the scenario's preempt (on or off)
  std::optional<Duration> preempt_min_gain;  // overrides the scenario's
  bool contain = true;                       // quarantine spills until their task is done
};

struct TaskOutcome {
  ScenarioTask spec;
  TaskState state = TaskState::Queued;
  std::optional<RobotId> robot;
  std::optional<int64_t> start;   // step
  std::optional<int64_t> finish;  // step
  // Spills: the step its robot began sweeping the zone, and how many steps the robot nearest
  // to the zone at the hit needed to get there (what a robot sent at once would have taken).
  std::optional<int64_t> on_zone;
  std::optional<int64_t> nearest_travel;
  bool late = false;
  int64_t lateness = 0;  // steps past the deadline (at the end of the run when unfinished)
  int32_t auctions = 0;
};

struct Totals {
  int32_t done = 0;
  int32_t unfinished = 0;
  int32_t missed_deadlines = 0;
  int64_t total_lateness = 0;        // steps
  int64_t makespan = 0;              // step of the last finish
  int64_t travel = 0;                // cells driven by all robots
  double utilisation = 0.0;          // busy robot-steps / (robots x steps of the run)
  int64_t steps = 0;                 // how long the run lasted
  uint64_t messages = 0;             // agent messages delivered
  int64_t traces_laid = 0;           // cells that got allergen from a robot's wheels
  int64_t material_cells = 0;        // cells with allergen at the end
  int64_t quarantine_crossings = 0;  // routes with no way around a quarantine
};

struct ScenarioResult {
  std::string strategy;
  std::vector<AuctionRecord> auctions;  // bids and times in steps (opened/closed as steps)
  std::vector<int64_t> auction_steps;   // step at which each auction closed
  std::vector<TaskOutcome> tasks;
  Totals totals;
};

Result<ScenarioResult> run_scenario(const Scenario& scenario, const RunOptions& options);

std::string format_report(const Scenario& scenario, const ScenarioResult& result);
nlohmann::json to_json(const Scenario& scenario, const ScenarioResult& result);

}  // namespace roboclean::scenario
