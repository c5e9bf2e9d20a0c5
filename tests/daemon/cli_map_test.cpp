// Black-box tests of `roboclean map ...` through the real binary.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/process.hpp"

namespace {

using ::testing::HasSubstr;

using roboclean::testing::CommandResult;

CommandResult run(const std::string& args) {
  return roboclean::testing::run_command(roboclean::testing::roboclean_binary() + " " + args);
}

std::string config(const char* name) {
  return std::string(ROBOCLEAN_SOURCE_DIR) + "/config/" + name;
}

TEST(CliMap, CheckSummarisesAValidMapAndZones) {
  CommandResult r =
      run("map check " + config("factory.map") + " --zones " + config("factory.zones.toml"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ok: 60x40 cells, 3 robots"));
  EXPECT_THAT(r.output, HasSubstr("8 zones, all reachable"));
}

TEST(CliMap, CheckReportsFileLineColumnAndFails) {
  std::string path = ::testing::TempDir() + "/bad.map";
  std::ofstream(path) << "3 2 1 0\nBEE\nEZE\n";
  CommandResult r = run("map check " + path);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr(path + ":3:2: unknown cell 'Z'"));
  CommandResult missing = run("map check /nonexistent.map");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("/nonexistent.map: cannot open"));
}

TEST(CliMap, EstimatePrintsThePapersZoneTwoFigures) {
  CommandResult r =
      run("map estimate " + config("factory.map") + " --robot 1 --zone 13 11 45 19 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["move"], 14);
  EXPECT_EQ(j["clean"], 2560);
  CommandResult text = run("map estimate " + config("factory.map") + " --robot 1 --zone 0 9 8 30");
  EXPECT_THAT(text.output, HasSubstr("MoveTime 7 + CleanTime 1680"));
}

TEST(CliMap, UsageErrorsExitTwo) {
  EXPECT_EQ(run("map estimate " + config("factory.map") + " --robot x --zone 1 2 3").exit_code, 2);
  EXPECT_EQ(run("map frobnicate").exit_code, 2);
  CommandResult bad_robot =
      run("map estimate " + config("factory.map") + " --robot 9 --zone 0 0 2 2");
  EXPECT_EQ(bad_robot.exit_code, 1);
  EXPECT_THAT(bad_robot.output, HasSubstr("robots 1..3"));
  CommandResult wrapping =
      run("map estimate " + config("factory.map") + " --robot 1 --zone 4294967296 0 4294967298 2");
  EXPECT_EQ(wrapping.exit_code, 2);
  EXPECT_THAT(wrapping.output, HasSubstr("--zone: coordinates are 0..10000"));
}

// `sim serve --keep-alive`: a value out of 0..3600 or not a number is refused before anything
// listens, naming the option.
TEST(CliSimServe, ABadKeepAliveIsRefusedNamingTheOption) {
  for (const char* value : {"-1", "3601", "soon", "99999999999999999999"}) {
    CommandResult r =
        run("sim serve --map " + config("factory.map") + " --port 0 --keep-alive " + value);
    EXPECT_EQ(r.exit_code, 2) << value << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("--keep-alive")) << value;
  }
}

}  // namespace
