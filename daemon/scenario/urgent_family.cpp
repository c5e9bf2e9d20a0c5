#include "daemon/scenario/urgent_family.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "agents/estimates.hpp"
#include "daemon/scenario/scenario_family.hpp"

namespace roboclean::scenario {

Scenario urgent_scenario(uint64_t seed) {
  // The comparison family's floors, zones and arrival pattern (tasks as fast as the fleet
  // cleans them), all routine; the spills come on top.
  FamilySpec spec{
      fmt::format("urgent-{}", seed), int32_t(3 + seed % 4), 0, false, false, seed * 7919 + 17};
  spec.tasks = spec.robots * 16;
  Scenario s = generate_scenario(spec);
  int64_t horizon = 0;
  for (ScenarioTask& t : s.tasks) {
    // A fifth faster than the fleet cleans: the routine load keeps every robot busy.
    int64_t earlier = t.at / 5;
    t.at -= earlier;
    t.deadline_step -= earlier;
    t.priority = kRoutinePriority;
    horizon = std::max(horizon, t.at);
  }
  uint64_t x = spec.seed;
  auto next = [&] { return (x = x * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; };
  int spills = 2 + int(next() % 2);
  for (int k = 0; k < spills; ++k) {
    ScenarioTask spill;
    spill.id = TaskId(s.tasks.size() + 1);
    spill.zone = ZoneId(1 + next() % s.zones.size());
    spill.priority = kSpillPriority;
    spill.at = horizon / 5 + int64_t(next() % uint64_t(std::max<int64_t>(1, 3 * horizon / 5)));
    spill.deadline_step = spill.at + 900 + int64_t(next() % 601);  // 15-25 minutes
    // Two cells of powder somewhere in the zone (one where the zone is one cell wide).
    const Rect& r = s.zones[size_t(spill.zone - 1)].rect;
    int32_t sx = r.x0 + int32_t(next() % uint64_t(r.x1 - r.x0));
    int32_t sy = r.y0 + int32_t(next() % uint64_t(r.y1 - r.y0));
    spill.spill = Rect{sx, sy, std::min(sx + 2, r.x1), sy + 1};
    s.tasks.push_back(spill);
  }
  return s;
}

bool spill_feasible(const Scenario& s, const ScenarioTask& spill) {
  const Zone* zone = nullptr;
  for (const Zone& z : s.zones) {
    if (z.id == spill.zone) zone = &z;
  }
  if (zone == nullptr) return false;
  Estimator estimator(s.map.grid);
  for (size_t base = 0; base < s.map.grid.bases().size(); ++base) {
    auto out = estimator.base_to_zone(base, zone->rect);
    if (out && spill.at + *out + Estimator::clean_time(zone->rect) <= spill.deadline_step) {
      return true;
    }
  }
  return false;
}

void add_run(const Scenario& s, const ScenarioResult& r, UrgentFigures& f) {
  ++f.runs;
  f.utilisation += r.totals.utilisation;
  f.traces_laid += r.totals.traces_laid;
  f.traces_left += r.totals.material_cells;
  f.crossings += r.totals.quarantine_crossings;
  for (const TaskOutcome& t : r.tasks) {
    if (t.spec.priority != kSpillPriority) {
      ++f.routine;
      f.routine_missed += t.late ? 1 : 0;
      continue;
    }
    ++f.spills;
    bool feasible = spill_feasible(s, t.spec);
    bool on_time = t.finish && !t.late;
    f.feasible += feasible ? 1 : 0;
    f.feasible_on_time += feasible && on_time ? 1 : 0;
    f.on_time += on_time ? 1 : 0;
    if (t.start) f.contain.push_back(*t.start - t.spec.at);
    if (!t.on_zone) continue;
    f.on_zone.push_back(*t.on_zone - t.spec.at);
    if (t.nearest_travel) {
      f.nearest.push_back(*t.nearest_travel);
      f.over_nearest.push_back(double(*t.on_zone - t.spec.at) /
                               double(std::max<int64_t>(1, *t.nearest_travel)));
    }
  }
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

double quantile(const std::vector<int64_t>& values, double q) {
  return quantile(std::vector<double>(values.begin(), values.end()), q);
}

}  // namespace roboclean::scenario
