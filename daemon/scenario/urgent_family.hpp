// Urgent work under routine load: a seeded family of generated factories, busy with routine
// zones, in which allergen spills (priority-0 tasks, 15-25 minutes to their deadline) arrive at
// random times; and the figures that compare strategies with preemption on and off.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "daemon/scenario/scenario.hpp"
#include "daemon/scenario/scenario_runner.hpp"

namespace roboclean::scenario {

inline constexpr int32_t kRoutinePriority = 2;
inline constexpr int32_t kSpillPriority = 0;

// Instance `seed` of the family: 3-6 robots, routine tasks arriving faster than the fleet can
// clean them, and two or three spills in the busy part of the shift.
Scenario urgent_scenario(uint64_t seed);

// Whether a robot waiting on its base when the spill arrived could have reached and cleaned the
// zone before its deadline (the family's own bound on what any strategy can do).
bool spill_feasible(const Scenario& s, const ScenarioTask& spill);

struct UrgentFigures {
  int32_t runs = 0;
  int32_t spills = 0;
  int32_t feasible = 0;          // spills a robot on its base could have made in time
  int32_t feasible_on_time = 0;  // of those, done by their deadline
  int32_t on_time = 0;
  std::vector<int64_t> contain;  // steps from the spill to the start of its cleaning
  int32_t routine = 0;
  int32_t routine_missed = 0;
  double utilisation = 0.0;  // summed over the runs
  int64_t traces_laid = 0;   // cells that got allergen from a robot's wheels
  int64_t traces_left = 0;   // cells with allergen when every task was done
  int64_t crossings = 0;     // routes that had no way around a quarantine
};

// Adds one run's outcome.
void add_run(const Scenario& s, const ScenarioResult& r, UrgentFigures& f);

// The q-th quantile (0..1) of the time to contain, in steps; -1 when there is none.
int64_t contain_quantile(const UrgentFigures& f, double q);

}  // namespace roboclean::scenario
