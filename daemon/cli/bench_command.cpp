// roboclean bench allocation [--json] [--only NAME]: every bid strategy on the comparison family.
#include <fmt/format.h>

#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "agents/bid_strategy.hpp"
#include "daemon/cli/commands.hpp"
#include "daemon/scenario/scenario_family.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean bench allocation [--json] [--only NAME] [--write-scenarios DIR]\n"
    "       roboclean bench optimum [--count N] [--first SEED] [--json]\n"
    "       roboclean bench urgent [--count N] [--first SEED] [--json]\n"
    "       roboclean bench localisation [--map FILE] [--count N] [--first SEED] [--legs L]\n"
    "       roboclean bench serial [--map FILE] [--count N] [--first SEED] [--time-scale X]";

struct Sum {
  int64_t missed = 0, lateness = 0, makespan = 0, travel = 0, done = 0, tasks = 0;
  double gap = 0;
  int gaps = 0;
};

int allocation(Args& args) {
  bool json = args.flag("--json");
  auto only = args.value("--only");
  auto write_dir = args.value("--write-scenarios");
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);
  nlohmann::json rows = nlohmann::json::array();
  std::map<std::string, Sum> sums;
  std::vector<std::string> strategies = strategy_names();
  if (!json) {
    std::cout << fmt::format("{:<18} {:<12} {:>5} {:>6} {:>10} {:>9} {:>8} {:>9} {:>7}\n",
                             "instance", "strategy", "done", "missed", "lateness", "makespan",
                             "travel", "optimum", "gap");
  }
  for (const auto& spec : scenario::comparison_family()) {
    if (only && spec.name.find(*only) == std::string::npos) continue;
    scenario::Scenario s = scenario::generate_scenario(spec);
    if (write_dir) {
      auto written = scenario::write_scenario(s, *write_dir);
      if (!written) {
        std::cerr << written.error().message << "\n";
        return kExitFailure;
      }
    }
    auto optimum = spec.all_at_start ? scenario::optimal_makespan(s) : std::nullopt;
    for (const std::string& name : strategies) {
      scenario::RunOptions options;
      options.strategy = name;
      auto r = scenario::run_scenario(s, options);
      if (!r) {
        std::cerr << spec.name << ": " << r.error().message << "\n";
        return kExitFailure;
      }
      const auto& t = r->totals;
      std::optional<double> gap;
      if (optimum && *optimum > 0) {
        if (auto m = scenario::model_makespan(s, *r)) gap = double(*m) / double(*optimum) - 1.0;
      }
      Sum& sum = sums[name];
      sum.missed += t.missed_deadlines;
      sum.lateness += t.total_lateness;
      sum.makespan += t.makespan;
      sum.travel += t.travel;
      sum.done += t.done;
      sum.tasks += int64_t(r->tasks.size());
      if (gap) sum.gap += *gap, ++sum.gaps;
      rows.push_back({{"instance", spec.name},
                      {"strategy", name},
                      {"robots", spec.robots},
                      {"tasks", spec.tasks},
                      {"done", t.done},
                      {"missed_deadlines", t.missed_deadlines},
                      {"total_lateness", t.total_lateness},
                      {"makespan", t.makespan},
                      {"travel", t.travel},
                      {"optimum", optimum ? nlohmann::json(*optimum) : nlohmann::json(nullptr)},
                      {"gap", gap ? nlohmann::json(*gap) : nlohmann::json(nullptr)}});
      if (!json) {
        std::cout << fmt::format("{:<18} {:<12} {:>5} {:>6} {:>10} {:>9} {:>8} {:>9} {:>7}\n",
                                 spec.name, name, t.done, t.missed_deadlines, t.total_lateness,
                                 t.makespan, t.travel, optimum ? std::to_string(*optimum) : "-",
                                 gap ? fmt::format("{:+.1f}%", 100 * *gap) : "-");
      }
    }
  }
  nlohmann::json summary = nlohmann::json::object();
  for (const auto& [name, sum] : sums) {
    summary[name] = {{"done", sum.done},
                     {"tasks", sum.tasks},
                     {"missed_deadlines", sum.missed},
                     {"total_lateness", sum.lateness},
                     {"makespan", sum.makespan},
                     {"travel", sum.travel},
                     {"mean_gap_small", sum.gaps ? sum.gap / sum.gaps : 0.0}};
  }
  if (json) {
    std::cout << nlohmann::json{{"rows", rows}, {"summary", summary}}.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << "\nsummary over the family\n";
  const Sum& paper = sums["paper"];
  for (const auto& [name, sum] : sums) {
    double fewer = paper.missed > 0 ? 1.0 - double(sum.missed) / double(paper.missed) : 0.0;
    std::cout << fmt::format(
        "  {:<12} done {}/{}  missed {:>4} ({:+.0f}% vs paper)  lateness {:>9}  makespan {:>8}  "
        "travel {:>8}  mean gap to optimum on small instances {:+.1f}%\n",
        name, sum.done, sum.tasks, sum.missed, -100 * fewer, sum.lateness, sum.makespan, sum.travel,
        sum.gaps ? 100 * sum.gap / sum.gaps : 0.0);
  }
  return kExitOk;
}

}  // namespace

int bench_command(Args& args) {
  auto sub = args.next_positional();
  if (sub == "allocation") return allocation(args);
  if (sub == "urgent") return bench_urgent(args);
  if (sub == "localisation") return bench_localisation(args);
  if (sub == "serial") return bench_serial(args);
  if (sub == "optimum") return bench_optimum(args);
  args.error(sub ? "unknown bench '" + *sub + "'" : "missing bench name");
  return usage_error(args, kUsage);
}

}  // namespace roboclean::cli
