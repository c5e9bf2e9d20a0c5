// A scenario: a run of the whole system on the simulator in virtual time (docs/architecture.md,
// "Scenarios").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agents/bid_strategy.hpp"
#include "agents/factory_map.hpp"
#include "agents/robot_agent.hpp"
#include "agents/task.hpp"
#include "agents/zone.hpp"
#include "base/result.hpp"
#include "simulator_backend/sim_config.hpp"

namespace roboclean::scenario {

struct ScenarioTask {
  TaskId id = 0;
  ZoneId zone = 0;
  int64_t deadline_step = 0;  // steps after the start
  int32_t priority = 1;
  int64_t at = 0;  // step at which it is submitted
  // An allergen spilled on these cells at `at`: the task is the allergen task that cleans it,
  // and the cells are quarantined until it is done (RunOptions::contain).
  std::optional<Rect> spill;
};

enum class FaultKind : uint8_t { Offline, Online, BinFull, EmptyBin, BatteryLow, Dirt };

struct Fault {
  int64_t at = 0;
  RobotId robot = 0;
  FaultKind kind = FaultKind::Offline;
  double charge = 5.0;            // battery_low: the charge left
  Rect area;                      // dirt: where
  std::string material = "dust";  // dirt: what
};

struct Scenario {
  std::string name;
  FactoryMap map;
  std::vector<Zone> zones;
  std::vector<ScenarioTask> tasks;
  std::vector<Fault> faults;
  std::string strategy = kDefaultStrategy;
  uint64_t seed = 1;
  int64_t start_seconds = 0;  // the factory clock at step 0, seconds after midnight
  int64_t seconds_per_step = 1;
  TieBreak tie_break = TieBreak::LowestRobotId;
  PreemptPolicy preempt;           // as [fleet] preempt, preempt_priority, max_suspensions
  sim::SimulatorConfig simulator;  // dirt off unless the scenario asks for it
};

// Reads a scenario file; every problem is reported as "file:line:column: key: reason".
Result<Scenario> load_scenario(const std::string& path);

const char* to_string(FaultKind kind);

}  // namespace roboclean::scenario
