#include "simulator_backend/simulator_backend.hpp"

#include <gtest/gtest.h>

#include "agents/virtual_executor.hpp"

namespace roboclean::sim {
namespace {

using std::chrono::seconds;

TEST(SimulatorBackend, AdvancesOneStepPerPeriodAndRepliesAsynchronously) {
  VirtualExecutor ex;
  auto map = parse_factory_map("4 1 1 0\nBEEE\n", "t");
  ASSERT_TRUE(map);
  SimulatorConfig config;
  config.dirt_per_hour_per_1000_cells = 0;
  SimulatorBackend backend(ex, std::make_unique<SimWorld>(std::move(*map), config), seconds(1));
  backend.start();
  bool replied = false;
  backend.clean_zone(1, Zone{1, "z", {}, Rect{3, 0, 4, 1}}, [&](Result<void> r) {
    EXPECT_TRUE(r);
    replied = true;
  });
  EXPECT_FALSE(replied);  // never inside the call
  ex.run_for(seconds(0));
  EXPECT_TRUE(replied);
  ex.run_for(seconds(5));
  EXPECT_EQ(backend.world().steps(), 5);
  std::optional<RobotStatus> status;
  backend.query_status(1, [&](Result<RobotStatus> s) { status = *s; });
  ex.run_for(seconds(0));
  ASSERT_TRUE(status);
  EXPECT_EQ(status->state, RobotState::Busy);
  std::vector<RobotInfo> robots;
  backend.discover([&](Result<std::vector<RobotInfo>> r) { robots = *r; });
  ex.run_for(seconds(0));
  ASSERT_EQ(robots.size(), 1U);
  EXPECT_EQ(robots[0].id, 1);
  backend.halt();
  ex.run_for(seconds(5));
  EXPECT_EQ(backend.world().steps(), 5);
}

}  // namespace
}  // namespace roboclean::sim
