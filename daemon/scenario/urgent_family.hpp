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
  std::vector<int64_t> contain;  // steps from the spill to its robot's start command
  std::vector<int64_t> on_zone;  // steps from the spill to its robot sweeping the zone
  std::vector<int64_t> nearest;  // steps the nearest robot at the spill needed to the zone
  // Per spill, on_zone over the nearest robot's travel at the hit (at least one step): 1.0 is
  // a robot that was sent at once from nearest the zone.
  std::vector<double> over_nearest;
  int32_t routine = 0;
  int32_t routine_missed = 0;
  double utilisation = 0.0;  // summed over the runs
  int64_t traces_laid = 0;   // cells that got allergen from a robot's wheels
  int64_t traces_left = 0;   // cells with allergen when every task was done
  int64_t crossings = 0;     // routes that had no way around a quarantine
};

// Adds one run's outcome.
void add_run(const Scenario& s, const ScenarioResult& r, UrgentFigures& f);

// The q-th quantile (0..1) of @p values (nearest rank); -1 when there is none.
double quantile(std::vector<double> values, double q);
double quantile(const std::vector<int64_t>& values, double q);

}  // namespace roboclean::scenario
