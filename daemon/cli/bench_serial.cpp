// roboclean bench serial [--map FILE] [--count N] [--first SEED] [--time-scale X]: zones cleaned by
// the neato_serial backend on an emulated Botvac, measured on the emulator's true pose: coverage,
// the robot's time against the paper's estimate, and the cost of a pallet the map does not show
// and of a robot carried off mid-run.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numeric>
#include <random>

#include "agents/zone.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/scenario/serial_clean_run.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean bench serial [--map FILE] [--count N] [--first SEED] [--time-scale X]\n"
    "  FILE defaults to config/factory.map (run from the source tree); each seed draws a zone of\n"
    "  3-5 x 3-4 cells within 16 cells of a robot's base";

// A zone near the robot's base with at most two obstacle cells, drawn by @p seed.
Zone draw_zone(const FactoryMap& map, RobotId robot, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Cell base = map.grid.bases()[size_t(robot - 1)];
  for (;;) {
    const int32_t w = 3 + int32_t(rng() % 3), h = 3 + int32_t(rng() % 2);
    const int32_t x0 = base.x - 16 + int32_t(rng() % 33), y0 = base.y - 16 + int32_t(rng() % 33);
    const Rect r{x0, y0, x0 + w, y0 + h};
    if (x0 < 0 || y0 < 0 || r.x1 > map.grid.width() || r.y1 > map.grid.height()) continue;
    int32_t blocked = 0;
    bool has_base = false;
    for (int32_t y = r.y0; y < r.y1; ++y)
      for (int32_t x = r.x0; x < r.x1; ++x) {
        blocked += map.grid.passable({x, y}) ? 0 : 1;
        has_base = has_base || map.grid.at({x, y}) == CellKind::Base;
      }
    if (blocked <= 2 && !has_base && validate_zone(Zone{1, "bench", {}, r}, map.grid))
      return Zone{int64_t(seed), fmt::format("bench {}", seed), {}, r};
  }
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

}  // namespace

int bench_serial(Args& args) {
  double scale = 1.0;
  const SeedRange range = seed_range(args, {4, 101});
  const int64_t count = range.count, first = range.first;
  if (auto v = args.value("--time-scale")) scale = std::strtod(std::string(*v).c_str(), nullptr);
  std::string map_path(args.value("--map").value_or("config/factory.map"));
  args.finish();
  if (!args.ok() || !(scale > 0 && scale <= 20)) return usage_error(args, kUsage);
  auto map = load_map(map_path);
  if (!map) {
    std::cerr << "roboclean: " << map.error().message << "\n";
    return kExitFailure;
  }
  std::cout << fmt::format(
      "{} zones (seeds {}-{}) on {}, physics at {}x real time; coverage on "
      "the emulator's true pose\n",
      count, first, first + count - 1, map_path, scale);
  std::cout << fmt::format("{:<6} {:<7} {:<16} {:>8} {:>8} {:>8} {:>9} {:>7}  {}\n", "seed",
                           "robot", "zone", "run", "cover", "sweep s", "estimate", "s/step",
                           "outcome");
  std::vector<double> plain_cover, per_step, pallet_cover, pallet_ratio, driven;
  int32_t docked = 0, lost = 0;
  for (int64_t seed = first; seed < first + count; ++seed) {
    const RobotId robot = RobotId(1 + seed % int64_t(map->grid.bases().size()));
    const Zone zone = draw_zone(*map, robot, uint64_t(seed));
    const std::string where =
        fmt::format("[{},{},{},{}]", zone.rect.x0, zone.rect.y0, zone.rect.x1, zone.rect.y1);
    scenario::SerialCleanOptions o;
    o.robot = robot;
    o.seed = uint64_t(seed);
    o.time_scale = scale;
    auto row = [&](const char* run, const scenario::SerialCleanResult& r) {
      const double s_per_step =
          r.estimate_steps > 0 ? r.sweep_seconds / double(r.estimate_steps) : 0;
      std::cout << fmt::format("{:<6} {:<7} {:<16} {:>8} {:>7.0f}% {:>8.0f} {:>9} {:>7.2f}  {}\n",
                               seed, robot, where, run, 100 * r.coverage, r.sweep_seconds,
                               r.estimate_steps, s_per_step,
                               r.error.empty() ? (r.docked ? "docked" : "parked") : r.error)
                << std::flush;
      return s_per_step;
    };
    const auto plain = scenario::run_serial_clean(*map, zone, o);
    per_step.push_back(row("plain", plain));
    plain_cover.push_back(plain.coverage);
    docked += plain.docked ? 1 : 0;

    // A pallet on the middle cell of the zone.
    o.pallet = Cell{(zone.rect.x0 + zone.rect.x1) / 2, (zone.rect.y0 + zone.rect.y1) / 2};
    if (map->grid.passable(*o.pallet)) {
      const auto r = scenario::run_serial_clean(*map, zone, o);
      row("pallet", r);
      int32_t free = 0;
      for (int32_t y = zone.rect.y0; y < zone.rect.y1; ++y)
        for (int32_t x = zone.rect.x0; x < zone.rect.x1; ++x)
          free += map->grid.passable({x, y}) ? 1 : 0;
      // Of the cells the pallet leaves free.
      pallet_cover.push_back(std::min(1.0, r.coverage * free / std::max(1, free - 1)));
      if (plain.sweep_seconds > 0 && r.swept)
        pallet_ratio.push_back(r.sweep_seconds / plain.sweep_seconds);
    }
    o.pallet.reset();
    o.kidnap_at = 3;
    const auto k = scenario::run_serial_clean(*map, zone, o);
    row("kidnap", k);
    lost += k.lost_reported ? 1 : 0;
    driven.push_back(k.driven_after_kidnap_mm);
  }
  auto cv = [&] {
    const double m = mean(per_step);
    double v = 0;
    for (double x : per_step)
      v += (x - m) * (x - m);
    return m > 0 ? std::sqrt(v / double(per_step.size())) / m : 0.0;
  };
  std::cout << fmt::format(
      "\nplain:  coverage mean {:.1f} %, min {:.1f} %; docked {}/{}; robot seconds per estimate "
      "step {:.2f} (spread {:.0f} % of the mean)\n",
      100 * mean(plain_cover), 100 * *std::min_element(plain_cover.begin(), plain_cover.end()),
      docked, count, mean(per_step), 100 * cv());
  if (!pallet_cover.empty())
    std::cout << fmt::format(
        "pallet: coverage of the cells it leaves free {:.1f} %; sweep time "
        "{:.2f}x the plain run's\n",
        100 * mean(pallet_cover), mean(pallet_ratio));
  std::cout << fmt::format(
      "kidnap: reported lost {}/{}; driven after it was carried off: mean "
      "{:.0f} mm, max {:.0f} mm\n",
      lost, count, mean(driven), *std::max_element(driven.begin(), driven.end()));
  return kExitOk;
}

}  // namespace roboclean::cli
