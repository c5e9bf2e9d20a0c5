// A fixed, seeded family of generated factory scenarios for comparing bid strategies, and the
// exhaustive optimum of the small ones.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daemon/scenario/scenario.hpp"
#include "daemon/scenario/scenario_runner.hpp"

namespace roboclean::scenario {

struct FamilySpec {
  std::string name;
  int32_t robots = 3;
  int32_t tasks = 10;
  bool dropouts = false;
  bool all_at_start = false;  // every task known at step 0 (the small, exactly solvable ones)
  uint64_t seed = 1;
};

// The comparison family: small exactly-solvable instances, then 3-20 robots with 10-200 tasks,
// half of them with robots dropping out.
std::vector<FamilySpec> comparison_family();

// COUNT small exactly-solvable instances shaped like the comparison family's eight (2-3 robots,
// 5-7 tasks, all known at the start), with seeds FIRST, FIRST+1, ...; the seed sets the shape.
std::vector<FamilySpec> small_family(int32_t count, uint64_t first);

// Builds one instance: a factory floor with conveyor lines and stations, bases on the walls,
// rectangular zones, tasks with deadlines and, if asked, robots going offline and coming back.
Scenario generate_scenario(const FamilySpec& spec);

// Writes an instance as DIR/NAME.map and DIR/NAME.toml, a scenario `scenario run` can replay.
Result<std::string> write_scenario(const Scenario& s, const std::string& dir);

// The least makespan over every assignment of tasks to robots (each robot cleans its zones one
// after another from its base; the last zone's trip home does not count). nullopt when the
// instance is too large to enumerate (more than 3^8 assignments).
std::optional<int64_t> optimal_makespan(const Scenario& s);

// The same model's makespan for the assignment a run produced (task -> robot).
std::optional<int64_t> model_makespan(const Scenario& s, const ScenarioResult& r);

}  // namespace roboclean::scenario
