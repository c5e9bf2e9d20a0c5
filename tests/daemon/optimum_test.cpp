// The small instances of `roboclean bench optimum` against their exhaustive optimum: the oracle
// is a true lower bound, a seed names one instance, and the default strategy stays within the
// scale issue's goal of 5 % on the seeds its rules were chosen on (the held-out figure is in
// docs/allocation.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "daemon/scenario/scenario_family.hpp"
#include "tests/support/process.hpp"

namespace roboclean::scenario {
namespace {

using ::testing::HasSubstr;

roboclean::testing::CommandResult run_bench(const std::string& args) {
  return roboclean::testing::run_command(roboclean::testing::roboclean_binary() + " bench " + args);
}

int64_t strategy_makespan(const Scenario& s, const std::string& strategy) {
  RunOptions options;
  options.strategy = strategy;
  auto r = run_scenario(s, options);
  EXPECT_TRUE(r) << r.error().message;
  auto m = r ? model_makespan(s, *r) : std::nullopt;
  EXPECT_TRUE(m) << s.name << ": not every task was done";
  return m.value_or(0);
}

TEST(Optimum, ASeedNamesOneInstanceWhateverTheRange) {
  FamilySpec alone = small_family(1, 7002)[0];
  FamilySpec third = small_family(3, 7000)[2];
  EXPECT_EQ(alone.name, third.name);
  EXPECT_EQ(alone.robots, third.robots);
  EXPECT_EQ(alone.tasks, third.tasks);
  Scenario a = generate_scenario(alone), b = generate_scenario(third);
  EXPECT_EQ(optimal_makespan(a), optimal_makespan(b));
}

TEST(Optimum, NoStrategyBeatsTheExhaustiveOptimum) {
  for (const FamilySpec& spec : small_family(10, 7000)) {
    Scenario s = generate_scenario(spec);
    auto optimum = optimal_makespan(s);
    ASSERT_TRUE(optimum) << spec.name;
    for (const std::string& strategy : strategy_names())
      EXPECT_GE(strategy_makespan(s, strategy), *optimum) << spec.name << " " << strategy;
  }
}

// Moves alone (the recontracting before exchanges and settling) averaged 9.8 % here.
TEST(Optimum, RecontractIsWithinFivePercentOfTheOptimumOnAverage) {
  double sum = 0;
  int n = 0;
  for (const FamilySpec& spec : small_family(100, 7000)) {
    Scenario s = generate_scenario(spec);
    auto optimum = optimal_makespan(s);
    ASSERT_TRUE(optimum && *optimum > 0) << spec.name;
    sum += double(strategy_makespan(s, "recontract")) / double(*optimum) - 1.0;
    ++n;
  }
  EXPECT_LE(sum / n, 0.05);
}

TEST(Optimum, TheBenchPrintsEveryStrategyAndRefusesABadCount) {
  auto r = run_bench("optimum --count 3 --first 7000 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["rows"].size(), strategy_names().size());
  ASSERT_EQ(j["instances"].size(), 3U);
  EXPECT_EQ(j["instances"][0]["seed"], 7000);
  EXPECT_TRUE(j["instances"][0]["makespan"].contains("recontract"));
  for (const char* count : {"0", "-1", "many"}) {
    auto bad = run_bench(std::string("optimum --count ") + count);
    EXPECT_EQ(bad.exit_code, 2) << count;
    EXPECT_THAT(bad.output, HasSubstr("usage: roboclean bench optimum")) << count;
    EXPECT_THAT(bad.output, HasSubstr("--count: ")) << count;
  }
  // A first seed near the end of the integers would wrap the range: refused, naming the option,
  // here and in the other seeded benchmarks that share the parsing.
  for (const char* bench : {"optimum", "urgent"}) {
    auto bad = run_bench(std::string(bench) + " --first 9223372036854775807");
    EXPECT_EQ(bad.exit_code, 2) << bench << ": " << bad.output;
    EXPECT_THAT(bad.output, HasSubstr("--first: 1 to 1099511627776")) << bench;
  }
}

}  // namespace
}  // namespace roboclean::scenario
