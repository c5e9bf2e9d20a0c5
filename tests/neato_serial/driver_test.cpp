// Our own driving against the emulated Botvac: moves to points on the bundled factory end where
// the robot truly is (the emulator's pose, not the estimate), a wall on the map is touched and
// slid along without a stop, a lift stops the wheels,
// a drop in the floor stops the robot before a wheel reaches it, and a robot that is not on the
// base it is said to be on is refused at the first scan.
#include "neato_serial/driver.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "agents/factory_map.hpp"
#include "serial_link/fd_transport.hpp"
#include "simulator_backend/botvac/botvac_server.hpp"
#include "tests/support/bundled_map.hpp"

namespace roboclean::neato_serial {
namespace {

class DriveEmulated : public ::testing::Test {
 protected:
  void open(RobotId robot = 1, double time_scale = 4.0) {
    sim::BotvacServerOptions options;
    options.robot = robot;
    options.time_scale = time_scale;
    options.scan_time = Duration(10);
    auto server = sim::BotvacServer::open_pty(map_, options);
    ASSERT_TRUE(server) << server.error().message;
    server_ = std::move(*server);
    tty_ = std::make_unique<TtyTransport>(server_->path(), clock_);
    console_ = std::make_unique<Console>(*tty_, clock_);
    driver_ = std::make_unique<Driver>(*console_, map_.grid, clock_);
  }
  sim::Pose truth() {
    sim::Pose p;
    server_->with_robot([&](sim::BotvacBody& b, sim::BotvacConsole&) { p = b.pose(); });
    return p;
  }
  Cell base(RobotId robot = 1) const { return map_.grid.bases()[size_t(robot - 1)]; }
  static double centre(int32_t i) { return (i + 0.5) * kCellMm; }

  FactoryMap map_ = testing::bundled_factory_map();
  SystemClock clock_;
  std::unique_ptr<sim::BotvacServer> server_;
  std::unique_ptr<TtyTransport> tty_;
  std::unique_ptr<Console> console_;
  std::unique_ptr<Driver> driver_;
  Driver::Check go_on_ = [] { return Go::On; };
};

TEST_F(DriveEmulated, DrivesToPointsAndIsWhereItThinks) {
  open();
  ASSERT_TRUE(driver_->take_control(base_pose(map_.grid, base())));
  const Cell b = base();
  // Out of the base and along the aisle: a few cells away in two legs.
  const Pose2 start = driver_->pose();
  const double dx = std::cos(start.theta), dy = std::sin(start.theta);
  const Cell first{b.x + int32_t(std::lround(3 * dx)), b.y + int32_t(std::lround(3 * dy))};
  ASSERT_TRUE(map_.grid.passable(first));
  auto a = driver_->go_to(centre(first.x), centre(first.y), go_on_);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(*a, Arrival::Arrived);
  const sim::Pose t = truth();
  EXPECT_LT(std::hypot(t.x - centre(first.x), t.y - centre(first.y)), 120.0)
      << "truly at " << t.x << "," << t.y;
  EXPECT_LT(std::hypot(t.x - driver_->pose().x, t.y - driver_->pose().y), 100.0);
  EXPECT_FALSE(driver_->lost());
  ASSERT_TRUE(driver_->release());
  server_->with_robot([](sim::BotvacBody& body, sim::BotvacConsole& console) {
    EXPECT_FALSE(console.test_mode());
    EXPECT_FALSE(body.lds_rotating());
  });
}

TEST_F(DriveEmulated, EveryMoveIsShort) {
  open();
  ASSERT_TRUE(driver_->take_control(base_pose(map_.grid, base())));
  const Pose2 start = driver_->pose();
  // Two metres ahead in one call: it goes in moves of at most 0.4 m.
  const double x = start.x + 1300 * std::cos(start.theta),
               y = start.y + 1300 * std::sin(start.theta);
  auto a = driver_->go_to(x, y, go_on_);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_GE(driver_->moves(), 4);
}

TEST_F(DriveEmulated, ALiftStopsTheWheels) {
  open();
  ASSERT_TRUE(driver_->take_control(base_pose(map_.grid, base())));
  const Pose2 start = driver_->pose();
  const double x = start.x + 1300 * std::cos(start.theta),
               y = start.y + 1300 * std::sin(start.theta);
  int calls = 0;
  Driver::Check lift_soon = [&] {
    if (++calls == 3)
      server_->with_robot([](sim::BotvacBody& b, sim::BotvacConsole&) { b.set_lifted(true); });
    return Go::On;
  };
  auto a = driver_->go_to(x, y, lift_soon);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(*a, Arrival::Lifted);
  server_->with_robot([](sim::BotvacBody& b, sim::BotvacConsole&) { EXPECT_FALSE(b.moving()); });
}

TEST_F(DriveEmulated, ADropAheadStopsTheRobotShortOfItAndNamesItsCell) {
  // In real time: the margin is what the robot covers between two sensor reads at full speed.
  open(1, 1.0);
  ASSERT_TRUE(driver_->take_control(base_pose(map_.grid, base())));
  const Cell b = base();
  const Pose2 start = driver_->pose();
  const int32_t dx = int32_t(std::lround(std::cos(start.theta))),
                dy = int32_t(std::lround(std::sin(start.theta)));
  const Cell drop{b.x + 3 * dx, b.y + 3 * dy}, beyond{b.x + 5 * dx, b.y + 5 * dy};
  ASSERT_TRUE(map_.grid.passable(beyond));
  server_->with_robot([&](sim::BotvacBody& body, sim::BotvacConsole&) { body.set_drop(drop, 80); });
  auto a = driver_->go_to(centre(beyond.x), centre(beyond.y), go_on_);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(*a, Arrival::Cliff);
  ASSERT_TRUE(driver_->drop_cell());
  EXPECT_EQ(*driver_->drop_cell(), drop);
  server_->with_robot([&](sim::BotvacBody& body, sim::BotvacConsole&) {
    EXPECT_FALSE(body.fallen());
    EXPECT_GT(body.closest_to_drop_mm(), 20.0) << "the wheels stopped that close to the edge";
    EXPECT_FALSE(body.moving());
    // Backed off: both drop sensors over the floor again.
    EXPECT_LT(body.drop_readings().left_mm, 40);
    EXPECT_LT(body.drop_readings().right_mm, 40);
  });
  // Turning on the spot beside it is no drop: the wheels do not go where the sensors look.
  auto turned = driver_->turn_to(start.theta + 1.5, go_on_);
  ASSERT_TRUE(turned) << turned.error().message;
  EXPECT_EQ(*turned, Arrival::Arrived);
}

TEST_F(DriveEmulated, HoldStopsTheWheelsAndQuitEndsTheMove) {
  open();
  ASSERT_TRUE(driver_->take_control(base_pose(map_.grid, base())));
  const Pose2 start = driver_->pose();
  const double x = start.x + 1300 * std::cos(start.theta),
               y = start.y + 1300 * std::sin(start.theta);
  int calls = 0;
  Driver::Check quit_soon = [&] { return ++calls >= 3 ? Go::Quit : Go::On; };
  auto a = driver_->go_to(x, y, quit_soon);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(*a, Arrival::Held);
  server_->with_robot([](sim::BotvacBody& b, sim::BotvacConsole&) { EXPECT_FALSE(b.moving()); });
  EXPECT_GT(std::hypot(truth().x - x, truth().y - y), 300.0);
}

TEST_F(DriveEmulated, AWrongStartIsRefusedAtTheFirstScan) {
  open(1);
  // Told it is on robot 3's base: the scan there does not fit.
  const Cell elsewhere = map_.grid.bases().size() > 2 ? base(3) : Cell{base().x + 6, base().y};
  auto r = driver_->take_control(base_pose(map_.grid, elsewhere));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
  EXPECT_NE(r.error().message.find("the first scan does not fit the map at cell"),
            std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace roboclean::neato_serial
