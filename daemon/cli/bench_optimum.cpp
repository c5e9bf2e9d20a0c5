// roboclean bench optimum [--count N] [--first SEED] [--json] [--write-scenarios DIR]: every bid
// strategy's makespan on small instances against the exhaustive optimum of the same model.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>

#include "agents/bid_strategy.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/scenario/scenario_family.hpp"
#include "daemon/scenario/urgent_family.hpp"  // scenario::quantile

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean bench optimum [--count N] [--first SEED] [--json] "
    "[--write-scenarios DIR]";

struct Gaps {
  std::vector<double> gaps;  // makespan / optimum - 1, one per instance
  int64_t missed = 0;
};

double mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v)
    sum += x;
  return v.empty() ? 0.0 : sum / double(v.size());
}

}  // namespace

int bench_optimum(Args& args) {
  bool json = args.flag("--json");
  const SeedRange range = seed_range(args, {100, 5000});
  const int64_t count = range.count, first = range.first;
  auto write_dir = args.value("--write-scenarios");
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);
  std::vector<std::string> strategies = strategy_names();
  std::vector<Gaps> gaps(strategies.size());
  nlohmann::json instances = nlohmann::json::array();
  for (const auto& spec : scenario::small_family(int32_t(count), uint64_t(first))) {
    scenario::Scenario s = scenario::generate_scenario(spec);
    if (write_dir) {
      if (auto written = scenario::write_scenario(s, *write_dir); !written) {
        std::cerr << written.error().message << "\n";
        return kExitFailure;
      }
    }
    auto optimum = scenario::optimal_makespan(s);
    if (!optimum || *optimum <= 0) {
      std::cerr << spec.name << ": no optimum (too large to enumerate)\n";
      return kExitFailure;
    }
    nlohmann::json makespans = nlohmann::json::object();
    for (size_t k = 0; k < strategies.size(); ++k) {
      scenario::RunOptions options;
      options.strategy = strategies[k];
      auto r = scenario::run_scenario(s, options);
      if (!r) {
        std::cerr << spec.name << ": " << r.error().message << "\n";
        return kExitFailure;
      }
      auto m = scenario::model_makespan(s, *r);
      if (!m) {
        std::cerr << spec.name << " (" << strategies[k] << "): not every task was done\n";
        return kExitFailure;
      }
      gaps[k].gaps.push_back(double(*m) / double(*optimum) - 1.0);
      makespans[strategies[k]] = *m;
      gaps[k].missed += r->totals.missed_deadlines;
    }
    instances.push_back({{"instance", spec.name},
                         {"seed", spec.seed},
                         {"robots", spec.robots},
                         {"tasks", spec.tasks},
                         {"optimum", *optimum},
                         {"makespan", makespans}});
  }
  nlohmann::json rows = nlohmann::json::array();
  if (!json) {
    std::cout << fmt::format("{} small instances (seeds {}-{}), makespan over the optimum\n", count,
                             first, first + count - 1);
    std::cout << fmt::format("{:<12} {:>9} {:>8} {:>8} {:>10} {:>7}\n", "strategy", "mean gap",
                             "p90", "worst", "at optimum", "missed");
  }
  for (size_t k = 0; k < strategies.size(); ++k) {
    const auto& g = gaps[k].gaps;
    auto at_optimum = std::count_if(g.begin(), g.end(), [](double x) { return x <= 0.0; });
    double worst = *std::max_element(g.begin(), g.end());
    rows.push_back({{"strategy", strategies[k]},
                    {"instances", g.size()},
                    {"mean_gap", mean(g)},
                    {"p90_gap", scenario::quantile(g, 0.9)},
                    {"worst_gap", worst},
                    {"at_optimum", at_optimum},
                    {"missed_deadlines", gaps[k].missed}});
    if (json) continue;
    std::cout << fmt::format("{:<12} {:>+8.1f}% {:>+7.1f}% {:>+7.1f}% {:>10} {:>7}\n",
                             strategies[k], 100 * mean(g), 100 * scenario::quantile(g, 0.9), 100 * worst,
                             at_optimum, gaps[k].missed);
  }
  if (json) std::cout << nlohmann::json{{"rows", rows}, {"instances", instances}}.dump(2) << "\n";
  return kExitOk;
}

}  // namespace roboclean::cli
