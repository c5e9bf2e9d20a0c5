#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "daemon/scenario/scenario_runner.hpp"
#include "tests/support/process.hpp"

namespace roboclean::scenario {
namespace {

using roboclean::testing::source_path;
using ::testing::HasSubstr;

std::map<TaskId, RobotId> winners(const ScenarioResult& r) {
  std::map<TaskId, RobotId> w;
  for (const auto& t : r.tasks) {
    if (t.robot) w[t.spec.id] = *t.robot;
  }
  return w;
}

TEST(Scenario, PaperInitialAllocationComesOutAsPrinted) {
  auto s = load_scenario(source_path("config/scenarios/paper-initial.toml"));
  ASSERT_TRUE(s) << s.error().message;
  RunOptions options;
  options.until = Until::Allocated;
  auto r = run_scenario(*s, options);
  ASSERT_TRUE(r);
  // Robot 1: tasks 4 and 2; robot 2: tasks 5 and 3; robot 3: task 1 (paper, section 3.4).
  EXPECT_EQ(winners(*r), (std::map<TaskId, RobotId>{{4, 1}, {2, 1}, {5, 2}, {3, 2}, {1, 3}}));
  ASSERT_EQ(r->auctions.size(), 5U);
  std::vector<TaskId> order;
  for (const auto& a : r->auctions)
    order.push_back(a.task);
  EXPECT_EQ(order, (std::vector<TaskId>{4, 5, 1, 2, 3}));
  EXPECT_EQ(r->auctions[3].bids[0].value, 14.0 + 2560.0);  // the paper's bid of agent 1
  EXPECT_EQ(r->auctions[4].bids[0].value, (7.0 + 1680.0) * 2);
}

TEST(Scenario, PaperAdditionalFollowsThePrintedBids) {
  auto s = load_scenario(source_path("config/scenarios/paper-additional.toml"));
  ASSERT_TRUE(s) << s.error().message;
  auto r = run_scenario(*s, RunOptions{});
  ASSERT_TRUE(r);
  auto w = winners(*r);
  EXPECT_EQ(w[6], 3);
  EXPECT_EQ(w[7], 1);
  const AuctionRecord& last = r->auctions.back();
  ASSERT_EQ(last.task, 7);
  EXPECT_LT(*last.bids[0].value, *last.bids[1].value);
  EXPECT_LT(*last.bids[1].value, *last.bids[2].value);
  EXPECT_EQ(r->totals.done, 7);
  EXPECT_EQ(r->totals.missed_deadlines, 0);
}

TEST(Scenario, ErrorsNameFileLineColumnAndKey) {
  std::string path = ::testing::TempDir() + "/bad-scenario.toml";
  std::ofstream(path) << "map = \"" << source_path("config/factory.map") << "\"\n"
                      << "strategy = \"fastest\"\n"
                      << "[[zones]]\nid = 1\nrect = [0, 0, 4, 4]\n"
                      << "[[tasks]]\nid = 1\nzone = 7\ndeadline = \"25:99\"\n"
                      << "[[faults]]\nat = 5\nkind = \"meteor\"\n"
                      << "[[faults]]\nat = 6\nkind = \"dirt\"\nrect = [\"a\", 0, 2, 2]\n";
  auto s = load_scenario(path);
  ASSERT_FALSE(s);
  EXPECT_THAT(s.error().message, HasSubstr(path + ":2:12: strategy: unknown bid strategy"));
  EXPECT_THAT(s.error().message, HasSubstr(path + ":8:8: tasks[0].zone: no zone with id 7"));
  EXPECT_THAT(s.error().message, HasSubstr(":9:12: tasks[0].deadline: must be a time of day"));
  EXPECT_THAT(s.error().message, HasSubstr(":12:8: faults[0].kind: must be one of"));
  EXPECT_THAT(s.error().message, HasSubstr(":16:8: faults[1].rect: must be four integers"));
}

TEST(Scenario, CliPrintsJsonWithTheDocumentedKeys) {
  auto run = roboclean::testing::run_command(
      roboclean::testing::roboclean_binary() + " scenario run " +
      source_path("config/scenarios/paper-initial.toml") + " --until allocated --json");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  auto j = nlohmann::json::parse(run.output);
  ASSERT_EQ(j["auctions"].size(), 5U);
  EXPECT_EQ(j["auctions"][0]["task"], 4);
  EXPECT_TRUE(j["auctions"][0]["bids"].contains("1"));
  EXPECT_EQ(j["auctions"][0]["winner"], 1);
  EXPECT_TRUE(j["tasks"][0].contains("late"));
  EXPECT_TRUE(j["totals"].contains("makespan"));
  auto text = roboclean::testing::run_command(
      roboclean::testing::roboclean_binary() + " scenario run " +
      source_path("config/scenarios/paper-initial.toml") + " --until 100");
  EXPECT_THAT(text.output, HasSubstr("manager robot"));
  EXPECT_THAT(text.output, HasSubstr("totals:"));
}

}  // namespace
}  // namespace roboclean::scenario
