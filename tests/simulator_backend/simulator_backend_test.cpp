#include "simulator_backend/simulator_backend.hpp"

#include <gtest/gtest.h>

#include "base/virtual_executor.hpp"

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
  bool stopped = false;
  backend.stop(seconds(1), [&] { stopped = true; });
  EXPECT_TRUE(stopped) << "nothing was in flight: stop() finishes at once";
  ex.run_for(seconds(5));
  EXPECT_EQ(backend.world().steps(), 5);
}

TEST(SimulatorBackend, StopAnswersWhatIsInFlightThenRefusesNewWork) {
  VirtualExecutor ex;
  auto map = parse_factory_map("4 1 1 0\nBEEE\n", "t");
  ASSERT_TRUE(map);
  SimulatorBackend backend(ex, std::make_unique<SimWorld>(std::move(*map), SimulatorConfig{}),
                           seconds(1));
  backend.start();
  std::optional<Result<void>> home;
  backend.send_to_base(1, [&](Result<void> r) { home = r; });
  bool stopped = false;
  backend.stop(seconds(5), [&] { stopped = true; });
  EXPECT_FALSE(stopped) << "the go-home answer is still due";
  ex.run_for(seconds(0));
  ASSERT_TRUE(home);
  EXPECT_TRUE(stopped);
  std::optional<Result<void>> late;
  backend.clean_zone(1, Zone{1, "z", {}, Rect{3, 0, 4, 1}}, [&](Result<void> r) { late = r; });
  ex.run_for(seconds(0));
  ASSERT_TRUE(late);
  ASSERT_FALSE(*late);
  EXPECT_EQ(late->error().code, Errc::Offline);
  EXPECT_TRUE(backend.world().status(1)->state != RobotState::Busy) << "a refused clean started";
}

}  // namespace
}  // namespace roboclean::sim
