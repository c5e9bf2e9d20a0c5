// roboclean scenario run FILE [--until all-done|allocated|STEP] [--strategy NAME] [--json]
#include <iostream>

#include "daemon/cli/commands.hpp"
#include "daemon/scenario/scenario_runner.hpp"

namespace roboclean::cli {
namespace {

constexpr const char* kUsage =
    "usage: roboclean scenario run FILE [--until all-done|allocated|STEP] [--strategy NAME] "
    "[--json]";

int run(Args& args) {
  bool json = args.flag("--json");
  auto until = args.value("--until");
  auto strategy = args.value("--strategy");
  auto path = args.next_positional();
  if (!path) args.error("missing FILE");
  scenario::RunOptions options;
  options.strategy = strategy;
  if (until && *until == "allocated") {
    options.until = scenario::Until::Allocated;
  } else if (until && *until != "all-done") {
    options.until = scenario::Until::Step;
    auto step = to_integer(args, "--until", *until);
    if (step && *step < 0) args.error("--until: the step must not be negative");
    options.step = step.value_or(0);
  }
  args.finish();
  if (!args.ok()) return usage_error(args, kUsage);
  auto s = scenario::load_scenario(*path);
  if (!s) {
    std::cerr << s.error().message << "\n";
    return kExitFailure;
  }
  auto result = scenario::run_scenario(*s, options);
  if (!result) {
    std::cerr << *path << ": " << result.error().message << "\n";
    return kExitFailure;
  }
  if (json) {
    std::cout << scenario::to_json(*s, *result).dump(2) << "\n";
  } else {
    std::cout << scenario::format_report(*s, *result);
  }
  return kExitOk;
}

}  // namespace

int scenario_command(Args& args) {
  auto sub = args.next_positional();
  if (sub == "run") return run(args);
  args.error(sub ? "unknown scenario command '" + *sub + "'" : "missing scenario command");
  return usage_error(args, kUsage);
}

}  // namespace roboclean::cli
