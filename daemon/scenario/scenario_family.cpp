#include "daemon/scenario/scenario_family.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "agents/estimates.hpp"
#include "simulator_backend/sim_world.hpp"

namespace roboclean::scenario {
namespace {

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed * 0x9e3779b97f4a7c15ULL + 1) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  int64_t uniform(int64_t lo, int64_t hi) { return lo + int64_t(next() % uint64_t(hi - lo + 1)); }

 private:
  uint64_t state_;
};

FactoryMap generate_floor(int32_t robots, Rng& rng) {
  int32_t w = 30 + 4 * robots;
  int32_t h = 20 + 2 * robots;
  std::vector<CellKind> cells(size_t(w) * size_t(h), CellKind::Empty);
  auto set = [&](int32_t x, int32_t y, CellKind k) {
    cells[size_t(y) * size_t(w) + size_t(x)] = k;
  };
  // Conveyor lines across the hall, with gaps at both ends and one in the middle.
  for (int32_t y = 6; y < h - 3; y += 7) {
    int32_t gap = int32_t(rng.uniform(w / 3, 2 * w / 3));
    for (int32_t x = 3; x < w - 3; ++x) {
      if (std::abs(x - gap) > 1) set(x, y, CellKind::Obstacle);
    }
  }
  // Processing stations: small blocks.
  for (int32_t k = 0; k < robots + 2; ++k) {
    int32_t x0 = int32_t(rng.uniform(3, w - 6)), y0 = int32_t(rng.uniform(2, h - 5));
    for (int32_t y = y0; y < y0 + 2; ++y) {
      for (int32_t x = x0; x < x0 + 3; ++x)
        set(x, y, CellKind::Obstacle);
    }
  }
  // Bases along the top and bottom walls, spread out.
  for (int32_t r = 0; r < robots; ++r) {
    int32_t x = 1 + int32_t((int64_t(r / 2) * (w - 2)) / std::max(1, (robots + 1) / 2));
    set(x, r % 2 == 0 ? 0 : h - 1, CellKind::Base);
  }
  return FactoryMap{Grid(w, h, std::move(cells)), robots, 0};
}

}  // namespace

// The shape follows from the seed, so that a seed names one instance whatever the range.
std::vector<FamilySpec> small_family(int32_t count, uint64_t first) {
  std::vector<FamilySpec> family;
  for (uint64_t seed = first; seed < first + uint64_t(count); ++seed) {
    family.push_back({fmt::format("small-s{}", seed), int32_t(2 + seed % 2),
                      int32_t(5 + (seed + 1) % 3), false, true, seed});
  }
  return family;
}

std::vector<FamilySpec> comparison_family() {
  std::vector<FamilySpec> family;
  for (int i = 0; i < 8; ++i) {
    family.push_back(
        {fmt::format("small-{}", i + 1), 2 + i % 2, 5 + i % 3, false, true, uint64_t(100 + i)});
  }
  struct Size {
    int32_t robots, tasks;
  };
  for (Size size : {Size{3, 10}, Size{5, 30}, Size{8, 60}, Size{12, 100}, Size{20, 200}}) {
    for (int variant = 0; variant < 2; ++variant) {
      family.push_back(
          {fmt::format("r{}-t{}{}", size.robots, size.tasks, variant == 1 ? "-dropouts" : ""),
           size.robots, size.tasks, variant == 1, false,
           uint64_t(size.robots * 1000 + size.tasks + variant)});
    }
  }
  return family;
}

Scenario generate_scenario(const FamilySpec& spec) {
  Rng rng(spec.seed);
  Scenario s;
  s.name = spec.name;
  s.seed = spec.seed;
  s.map = generate_floor(spec.robots, rng);
  const Grid& g = s.map.grid;
  s.simulator.dirt_per_hour_per_1000_cells = 0;
  int32_t zone_count = std::max(6, spec.robots * 2);
  while (int32_t(s.zones.size()) < zone_count) {
    int32_t zw = int32_t(rng.uniform(3, 8)), zh = int32_t(rng.uniform(2, 5));
    int32_t x = int32_t(rng.uniform(0, g.width() - zw)),
            y = int32_t(rng.uniform(1, g.height() - zh - 1));
    Zone z{ZoneId(s.zones.size() + 1),
           fmt::format("zone {}", s.zones.size() + 1),
           {},
           Rect{x, y, x + zw, y + zh}};
    if (!validate_zone(z, g)) continue;
    Estimator est(g);
    bool reachable = true;
    for (size_t b = 0; b < g.bases().size(); ++b)
      reachable = reachable && est.base_to_zone(b, z.rect);
    if (reachable) s.zones.push_back(z);
  }
  // Work arrives over a shift; deadlines leave each task between 1x and 4x the time it takes
  // one robot, plus a share of the queue, so some are tight and some are easy.
  int64_t mean_task = 0;
  for (const Zone& z : s.zones)
    mean_task += Estimator::clean_time(z.rect) + 40;
  mean_task /= int64_t(s.zones.size());
  int64_t horizon = spec.all_at_start ? 0 : mean_task * spec.tasks / spec.robots;
  for (int32_t i = 0; i < spec.tasks; ++i) {
    ScenarioTask t;
    t.id = i + 1;
    t.zone = ZoneId(rng.uniform(1, int64_t(s.zones.size())));
    t.priority = int32_t(rng.uniform(1, 3));
    t.at = horizon == 0 ? 0 : rng.uniform(0, horizon);
    const Zone& z = s.zones[size_t(t.zone - 1)];
    int64_t own = Estimator::clean_time(z.rect) + 60;
    int64_t slack = spec.all_at_start ? own * spec.tasks / spec.robots : own * rng.uniform(1, 4);
    t.deadline_step = t.at + own + slack;
    s.tasks.push_back(t);
  }
  if (spec.dropouts) {
    for (int32_t k = 0; k < std::max(1, spec.robots / 3); ++k) {
      Fault off;
      off.robot = RobotId(rng.uniform(1, spec.robots));
      off.at = rng.uniform(horizon / 8, horizon / 2 + 1);
      off.kind = FaultKind::Offline;
      Fault on = off;
      on.kind = FaultKind::Online;
      on.at = off.at + rng.uniform(mean_task, 4 * mean_task);
      s.faults.push_back(off);
      s.faults.push_back(on);
    }
  }
  return s;
}

Result<std::string> write_scenario(const Scenario& s, const std::string& dir) {
  const Grid& g = s.map.grid;
  std::string map_path = fmt::format("{}/{}.map", dir, s.name);
  std::ofstream map(map_path);
  map << fmt::format("# generated by roboclean bench allocation (seed {})\n{} {} {} {}\n", s.seed,
                     g.width(), g.height(), s.map.robot_count, s.map.step_ms);
  for (int32_t y = 0; y < g.height(); ++y) {
    for (int32_t x = 0; x < g.width(); ++x)
      map << "EOB"[int(g.at({x, y}))];
    map << "\n";
  }
  std::string path = fmt::format("{}/{}.toml", dir, s.name);
  std::ofstream out(path);
  out << fmt::format("name = \"{}\"\nmap = \"{}.map\"\nstrategy = \"{}\"\nseed = {}\n", s.name,
                     s.name, s.strategy, s.seed);
  for (const Zone& z : s.zones) {
    out << fmt::format("\n[[zones]]\nid = {}\nname = \"{}\"\nrect = [{}, {}, {}, {}]\n", z.id,
                       z.name, z.rect.x0, z.rect.y0, z.rect.x1, z.rect.y1);
  }
  for (const ScenarioTask& t : s.tasks) {
    out << fmt::format("\n[[tasks]]\nid = {}\nzone = {}\ndeadline = {}\npriority = {}\nat = {}\n",
                       t.id, t.zone, t.deadline_step, t.priority, t.at);
  }
  for (const Fault& f : s.faults) {
    out << fmt::format("\n[[faults]]\nat = {}\nrobot = {}\nkind = \"{}\"\n", f.at, f.robot,
                       to_string(f.kind));
  }
  if (!map || !out) return fail(Errc::Io, fmt::format("{}: cannot write the scenario", dir));
  return path;
}

namespace {

struct Trip {
  int64_t full = 0;  // out, sweep and home
  int64_t home = 0;  // the trip home alone
};

// Times one robot cleaning one zone from its base, by running the simulator.
Trip time_trip(const Scenario& s, RobotId robot, const Zone& zone) {
  sim::SimulatorConfig c = s.simulator;
  c.dirt_per_hour_per_1000_cells = 0;
  sim::SimWorld world(s.map, c);
  Trip t;
  if (!world.clean_zone(robot, zone)) return {INT32_MAX, 0};
  int64_t swept = -1;
  while (world.phase(robot) != sim::SimWorld::Phase::Docked) {
    world.step();
    ++t.full;
    if (swept < 0 && world.phase(robot) != sim::SimWorld::Phase::ToZone &&
        world.phase(robot) != sim::SimWorld::Phase::Cleaning) {
      swept = t.full;
    }
  }
  t.home = t.full - std::max<int64_t>(0, swept);
  return t;
}

using TripTable = std::map<std::pair<RobotId, ZoneId>, Trip>;

TripTable trips(const Scenario& s) {
  TripTable table;
  for (RobotId r = 1; r <= s.map.robot_count; ++r) {
    for (const ScenarioTask& t : s.tasks) {
      auto key = std::make_pair(r, t.zone);
      if (table.count(key) != 0) continue;
      auto z =
          std::find_if(s.zones.begin(), s.zones.end(), [&](auto& x) { return x.id == t.zone; });
      table[key] = time_trip(s, r, *z);
    }
  }
  return table;
}

int64_t makespan_of(const Scenario& s, const TripTable& table, const std::vector<RobotId>& owner) {
  int64_t worst = 0;
  for (RobotId r = 1; r <= s.map.robot_count; ++r) {
    int64_t total = 0, longest_home = 0;
    bool any = false;
    for (size_t i = 0; i < s.tasks.size(); ++i) {
      if (owner[i] != r) continue;
      const Trip& trip = table.at({r, s.tasks[i].zone});
      total += trip.full;
      longest_home = std::max(longest_home, trip.home);
      any = true;
    }
    if (any) worst = std::max(worst, total - longest_home);  // the longest way home comes last
  }
  return worst;
}

}  // namespace

std::optional<int64_t> optimal_makespan(const Scenario& s) {
  size_t n = s.tasks.size();
  auto robots = size_t(s.map.robot_count);
  double assignments = std::pow(double(robots), double(n));
  if (assignments > 6561.0) return std::nullopt;
  TripTable table = trips(s);
  std::vector<RobotId> owner(n, 1);
  int64_t best = INT64_MAX;
  for (uint64_t code = 0; code < uint64_t(assignments); ++code) {
    uint64_t c = code;
    for (size_t i = 0; i < n; ++i, c /= robots)
      owner[i] = RobotId(1 + c % robots);
    best = std::min(best, makespan_of(s, table, owner));
  }
  return best;
}

std::optional<int64_t> model_makespan(const Scenario& s, const ScenarioResult& r) {
  std::vector<RobotId> owner;
  for (const TaskOutcome& t : r.tasks) {
    if (!t.robot || t.state != TaskState::Done) return std::nullopt;
    owner.push_back(*t.robot);
  }
  return makespan_of(s, trips(s), owner);
}

}  // namespace roboclean::scenario
