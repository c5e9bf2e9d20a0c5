// roboclean bench urgent [--count N] [--first SEED] [--preempt-min-gain D] [--json]: every bid
// strategy, with preemption on and off, on the urgent-work family (allergen spills under
// routine load).
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "agents/bid_strategy.hpp"
#include "base/time.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/scenario/urgent_family.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean bench urgent [--count N] [--first SEED] [--preempt-min-gain DURATION] "
    "[--json]";

double percent(int64_t part, int64_t whole) {
  return whole > 0 ? 100.0 * double(part) / double(whole) : 0.0;
}

nlohmann::json figures_json(const scenario::UrgentFigures& f) {
  return {{"runs", f.runs},
          {"spills", f.spills},
          {"feasible", f.feasible},
          {"feasible_on_time", f.feasible_on_time},
          {"on_time", f.on_time},
          {"dispatch_median_steps", scenario::quantile(f.contain, 0.5)},
          {"dispatch_p95_steps", scenario::quantile(f.contain, 0.95)},
          {"on_zone_median_steps", scenario::quantile(f.on_zone, 0.5)},
          {"on_zone_p95_steps", scenario::quantile(f.on_zone, 0.95)},
          {"over_nearest_median", scenario::quantile(f.over_nearest, 0.5)},
          {"over_nearest_p95", scenario::quantile(f.over_nearest, 0.95)},
          {"nearest_median_steps", scenario::quantile(f.nearest, 0.5)},
          {"nearest_p95_steps", scenario::quantile(f.nearest, 0.95)},
          {"routine", f.routine},
          {"routine_missed", f.routine_missed},
          {"mean_utilisation", f.runs ? f.utilisation / f.runs : 0.0},
          {"traces_laid", f.traces_laid},
          {"traces_left", f.traces_left},
          {"quarantine_crossings", f.crossings}};
}

}  // namespace

int bench_urgent(Args& args) {
  bool json = args.flag("--json");
  const SeedRange range = seed_range(args, {100, 1});
  const int64_t count = range.count, first = range.first;
  std::optional<Duration> min_gain;
  if (auto v = args.value("--preempt-min-gain")) {
    min_gain = parse_duration(*v);
    if (!min_gain) args.error("--preempt-min-gain: not a duration: " + std::string(*v));
  }
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);
  nlohmann::json rows = nlohmann::json::array();
  if (!json) {
    std::cout << fmt::format("{} factories (seeds {}-{}); times in steps of one second\n", count,
                             first, first + count - 1);
    std::cout << "dispatch: spill to start command; on zone: spill to sweeping the zone; "
                 "x nearest: on zone over the nearest robot's travel at the spill\n";
    std::cout << fmt::format(
        "{:<12} {:<8} {:<10} {:>6} {:>15} {:>8} {:>5} {:>7} {:>5} {:>9} {:>5} {:>14} {:>5} "
        "{:>12}\n",
        "strategy", "preempt", "quarantine", "spills", "on time (bound)", "dispatch", "p95",
        "on zone", "p95", "x nearest", "p95", "routine missed", "util", "traces/left");
  }
  struct Mode {
    bool preempt, contain;
  };
  for (const std::string& name : strategy_names()) {
    for (Mode mode : {Mode{true, true}, Mode{false, true}, Mode{true, false}}) {
      scenario::UrgentFigures f;
      for (int64_t seed = first; seed < first + count; ++seed) {
        scenario::Scenario s = scenario::urgent_scenario(uint64_t(seed));
        scenario::RunOptions options;
        options.strategy = name;
        options.preempt = mode.preempt;
        options.preempt_min_gain = min_gain;
        options.contain = mode.contain;
        auto r = scenario::run_scenario(s, options);
        if (!r) {
          std::cerr << s.name << ": " << r.error().message << "\n";
          return kExitFailure;
        }
        scenario::add_run(s, *r, f);
      }
      nlohmann::json row = figures_json(f);
      row["strategy"] = name;
      row["preempt"] = mode.preempt ? "urgent" : "never";
      row["quarantine"] = mode.contain;
      rows.push_back(row);
      if (json) continue;
      using scenario::quantile;
      std::cout << fmt::format(
          "{:<12} {:<8} {:<10} {:>6} {:>6.1f}% ({:>5.1f}%) {:>8} {:>5} {:>7} {:>5} {:>9.2f} "
          "{:>5.2f} {:>6} ({:>4.1f}%) {:>4.0f}% {:>6}/{:<5}\n",
          name, mode.preempt ? "urgent" : "never", mode.contain ? "on" : "off", f.spills,
          percent(f.on_time, f.spills), percent(f.feasible_on_time, f.feasible),
          quantile(f.contain, 0.5), quantile(f.contain, 0.95), quantile(f.on_zone, 0.5),
          quantile(f.on_zone, 0.95), quantile(f.over_nearest, 0.5), quantile(f.over_nearest, 0.95),
          f.routine_missed, percent(f.routine_missed, f.routine),
          percent(int64_t(f.utilisation * 1000), f.runs * 1000), f.traces_laid, f.traces_left);
    }
  }
  if (json) std::cout << nlohmann::json{{"rows", rows}}.dump(2) << "\n";
  return kExitOk;
}

}  // namespace roboclean::cli
