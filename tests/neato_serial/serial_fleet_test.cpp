// The neato_serial backend under the real contract net, against emulated Botvacs on ptys: a task
// is auctioned, swept on our own navigation (coverage measured on the emulator's true pose) and
// the robot docks through SEND_TO_BASE; a robot whose agent stops polling stops its wheels; a
// kidnapped robot reports lost and hands its task to the other; a cable pulled and put back
// mid-task costs nothing; a pallet the map does not show is skipped and reported, and so is a
// drop in the floor, which no wheel reaches; a robot told to start where it is not is refused
// and says why.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <future>
#include <map>
#include <set>
#include <thread>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/real_executor.hpp"
#include "neato_serial/serial_backend.hpp"
#include "simulator_backend/botvac/botvac_server.hpp"
#include "simulator_backend/on_loop.hpp"
#include "tests/neato_serial/emulated_robot.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::neato_serial {
namespace {

using roboclean::testing::eventually;
using sim::run_on;
using namespace std::chrono_literals;
using testing::EmulatedRobot;

constexpr const char* kMap =
    "12 8 2 0\n"
    "BEEEEOEEEEEE\n"
    "EEEEEOEEEEEE\n"
    "EEEOOEEEEEEE\n"
    "EEEOOEEEEEEE\n"
    "EEEEEEEEEEEE\n"
    "EEEEEEEEOOEE\n"
    "EEEEEEEEEEEE\n"
    "EEEEEEEEEEEB\n";
const Zone kWest{1, "West", {}, {0, 4, 3, 7}};
const Zone kEast{2, "East", {}, {7, 0, 11, 2}};  // the floor has no symmetry: a scan fits one place

std::shared_ptr<const FactoryMap> floor_map(const char* text = kMap) {
  return std::make_shared<const FactoryMap>(parse_factory_map(text, "serial.map").value());
}

struct Ledger final : FleetObserver {
  std::map<TaskId, std::set<RobotId>> holders;
  void on_task_changed(const TaskRecord& r) override {
    if (r.robot) holders[r.task.id].insert(*r.robot);
  }
};

class SerialFleetTest : public ::testing::Test {
 protected:
  void TearDown() override {
    if (allocator_) run_on(agents_loop_, [this] { allocator_.reset(); });
    agents_loop_.stop();
    backend_.reset();
    robots_.clear();
  }

  void add_robot(RobotId id, std::shared_ptr<const FactoryMap> floor = nullptr,
                 double time_scale = 3.0) {
    auto r = EmulatedRobot::open(floor ? *floor : *map_, id,
                                 dir_.path() + "/botvac-" + std::to_string(id), time_scale);
    ASSERT_TRUE(r) << r.error().message;
    robots_.push_back(std::move(*r));
  }

  SerialBackendConfig config() {
    SerialBackendConfig c;
    c.factory_map = map_;
    for (auto& r : robots_)
      c.robots.push_back({r->link, std::nullopt});
    c.watchdog = watchdog_;
    c.dock_wait = Duration(30'000);
    return c;
  }

  void start(SerialBackendConfig c, bool agents = true) {
    agents_loop_.start_thread();
    backend_ = std::make_unique<SerialBackend>(agents_loop_, std::move(c), clock_);
    if (!agents) {
      run_on(agents_loop_, [&] { backend_->start(); });
      return;
    }
    AllocatorConfig ac;
    ac.agent.poll_interval = Duration{300};
    ac.agent.bid_timeout = roboclean::testing::scaled(2s);
    ac.agent.lost_run_hold = Duration(2'000);
    ac.grid = &map_->grid;
    run_on(agents_loop_, [&] {
      allocator_ = std::make_unique<AllocatorAgent>(agents_loop_, *backend_, bus_,
                                                    *make_strategy("recontract"), ac,
                                                    std::vector<Zone>{kWest, kEast});
      allocator_->add_observer(&ledger_);
      backend_->start();
      allocator_->start();
    });
    // Every robot bids from the first auction on.
    ASSERT_TRUE(eventually(
        [&] {
          return run_on(agents_loop_, [&] {
            auto robots = allocator_->robots();
            return robots.size() == robots_.size() &&
                   std::all_of(robots.begin(), robots.end(),
                               [](const auto& r) { return r.online; });
          });
        },
        20s));
  }

  TaskId submit(const Zone& zone) {
    auto r = run_on(agents_loop_, [&] {
      TaskRequest t;
      t.zone = zone.id;
      t.deadline = agents_loop_.now() + std::chrono::hours(1);
      return allocator_->submit(t);
    });
    EXPECT_TRUE(r) << r.error().message;
    return r ? r->task.id : 0;
  }
  std::optional<TaskRecord> task(TaskId id) {
    return run_on(agents_loop_, [&]() -> std::optional<TaskRecord> {
      for (const TaskRecord& r : allocator_->tasks())
        if (r.task.id == id) return r;
      return std::nullopt;
    });
  }
  bool reaches(TaskId id, TaskState state, std::chrono::milliseconds within) {
    return eventually(
        [&] {
          auto t = task(id);
          return t && t->task.state == state;
        },
        within);
  }
  Result<RobotStatus> status(RobotId id) {
    std::promise<Result<RobotStatus>> p;
    run_on(agents_loop_,
           [&] { backend_->query_status(id, [&](Result<RobotStatus> s) { p.set_value(s); }); });
    return p.get_future().get();
  }
  Result<void> command(const std::function<void(RobotBackend::CommandCallback)>& call) {
    std::promise<Result<void>> p;
    run_on(agents_loop_, [&] { call([&](Result<void> r) { p.set_value(r); }); });
    return p.get_future().get();
  }

  std::shared_ptr<const FactoryMap> map_ = floor_map();
  Duration watchdog_{10'000};
  roboclean::testing::TempDir dir_;
  SystemClock clock_;
  std::vector<std::unique_ptr<EmulatedRobot>> robots_;
  RealExecutor agents_loop_;
  std::unique_ptr<SerialBackend> backend_;
  InProcessBus bus_{agents_loop_};
  Ledger ledger_;
  std::unique_ptr<AllocatorAgent> allocator_;
};

TEST_F(SerialFleetTest, ATaskIsSweptOnOurOwnNavigationAndTheRobotDocks) {
  add_robot(1);
  add_robot(2);
  start(config());
  const TaskId id = submit(kWest);
  ASSERT_TRUE(reaches(id, TaskState::Done, 120s));
  EXPECT_EQ(task(id)->robot, RobotId{1});
  EXPECT_GE(robots_[0]->covered(kWest.rect, map_->grid), 0.95);
  EXPECT_TRUE(eventually([&] { return robots_[0]->on_base(); }, 60s))
      << "truly at " << robots_[0]->pose().x << "," << robots_[0]->pose().y;
  EXPECT_TRUE(eventually(
      [&] {
        auto s = status(1);
        return s && s->docked && s->state == RobotState::Idle;
      },
      10s));
}

TEST_F(SerialFleetTest, WithoutStatusReadsTheWatchdogStopsTheWheels) {
  watchdog_ = Duration(1'500);
  add_robot(1);
  start(config(), /*agents=*/false);
  ASSERT_TRUE(status(1));
  ASSERT_TRUE(command([&](auto done) { backend_->clean_zone(1, kEast, std::move(done)); }));
  // Moving while its agent polls...
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(status(1));
    std::this_thread::sleep_for(300ms);
  }
  const sim::Pose before = robots_[0]->pose();
  // ...then no one asks: within the watchdog and one move, the wheels stop.
  std::this_thread::sleep_for(3s);
  const sim::Pose held = robots_[0]->pose();
  std::this_thread::sleep_for(1500ms);
  const sim::Pose later = robots_[0]->pose();
  EXPECT_LT(std::hypot(later.x - held.x, later.y - held.y), 1.0) << "it went on without its agent";
  EXPECT_LT(std::hypot(held.x - before.x, held.y - before.y), 1500.0);
  // The agent is back: the run goes on.
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(status(1));
    std::this_thread::sleep_for(300ms);
  }
  const sim::Pose resumed = robots_[0]->pose();
  EXPECT_GT(std::hypot(resumed.x - later.x, resumed.y - later.y), 100.0);
}

TEST_F(SerialFleetTest, AKidnappedRobotReportsLostAndTheOtherCleansTheZone) {
  add_robot(1);
  add_robot(2);
  start(config());
  const TaskId id = submit(kWest);
  ASSERT_TRUE(reaches(id, TaskState::Running, 60s));
  ASSERT_EQ(task(id)->robot, RobotId{1});
  std::this_thread::sleep_for(1s);
  // Carried two metres and turned, the odometry none the wiser.
  robots_[0]->server->with_robot([](sim::BotvacBody& b, sim::BotvacConsole&) {
    b.place({9.5 * kCellMm, 6.5 * kCellMm, 2.0});
  });
  ASSERT_TRUE(eventually(
      [&] {
        auto s = status(1);
        return s && s->state == RobotState::Error &&
               s->error.find("localisation lost") != std::string::npos;
      },
      30s));
  ASSERT_TRUE(reaches(id, TaskState::Done, 180s));
  EXPECT_EQ(task(id)->robot, RobotId{2});
}

TEST_F(SerialFleetTest, ACablePulledAndPutBackMidTaskCostsNothing) {
  add_robot(1);
  add_robot(2);
  start(config());
  const TaskId id = submit(kWest);
  ASSERT_TRUE(reaches(id, TaskState::Running, 60s));
  std::this_thread::sleep_for(2s);
  std::filesystem::remove(robots_[0]->link);
  robots_[0]->server->unplug();
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(robots_[0]->server->replug());
  robots_[0]->relink();  // a new /dev/pts number behind the same name
  ASSERT_TRUE(reaches(id, TaskState::Done, 180s));
  EXPECT_GE(robots_[0]->covered(kWest.rect, map_->grid), 0.95);
}

TEST_F(SerialFleetTest, APalletTheMapDoesNotShowIsSkippedAndTheRestSwept) {
  // The floor as it is today: a pallet at (1, 5) in the west zone.
  std::string today = kMap;
  today[today.find('\n') + 1 + 5 * 13 + 1] = 'O';
  add_robot(1, floor_map(today.c_str()));
  add_robot(2);
  start(config());
  const TaskId id = submit(kWest);
  ASSERT_TRUE(reaches(id, TaskState::Done, 180s));
  EXPECT_EQ(task(id)->robot, RobotId{1});
  EXPECT_GE(robots_[0]->covered(kWest.rect, map_->grid), 7.0 / 9.0);
}

TEST_F(SerialFleetTest, ADropInTheFloorIsSkippedWithoutAWheelOverItAndTheRestSwept) {
  // An open drain at (1, 5) in the west zone: the laser and the bumpers do not see it. In real
  // time, since the drop sensors' margin is what the robot covers between two reads.
  const Cell drain{1, 5};
  for (RobotId id : {1, 2}) {
    add_robot(id, nullptr, 1.0);
    robots_.back()->server->with_robot(
        [&](sim::BotvacBody& b, sim::BotvacConsole&) { b.set_drop(drain, 120); });
  }
  start(config());
  const TaskId id = submit(kWest);
  ASSERT_TRUE(reaches(id, TaskState::Done, 300s))
      << "auctions " << task(id)->auctions << ": a robot that falls in ends its run lifted";
  EmulatedRobot& robot = *robots_[size_t(*task(id)->robot - 1)];
  EXPECT_FALSE(robot.fallen());
  EXPECT_GT(robot.closest_to_drop_mm(), 10.0) << "how close a wheel came to the drain's edge";
  EXPECT_FALSE(robot.has_been_in(drain)) << "the robot's centre went over the drain";
  EXPECT_GE(robot.covered(kWest.rect, map_->grid), 7.0 / 9.0);
}

TEST_F(SerialFleetTest, ARobotNotWhereItsConfigSaysIsRefusedAndSaysWhy) {
  add_robot(1);
  // Left out on the floor by the night shift, while its config says it starts on its base.
  robots_[0]->server->with_robot([](sim::BotvacBody& b, sim::BotvacConsole&) {
    b.place({7.5 * kCellMm, 3.5 * kCellMm, -1.57});
  });
  start(config(), /*agents=*/false);
  auto r = command([&](auto done) { backend_->clean_zone(1, kEast, std::move(done)); });
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
  EXPECT_NE(r.error().message.find("does not fit the map"), std::string::npos) << r.error().message;
  // Out of service where the agents see it (they hand its tasks to others), until it is found
  // on a base again.
  auto s = status(1);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->state, RobotState::Error);
  EXPECT_NE(s->error.find("does not fit the map"), std::string::npos) << s->error;
  EXPECT_NE(s->error.find("is the robot on its base at ("), std::string::npos) << s->error;
  robots_[0]->server->with_robot([](sim::BotvacBody& b, sim::BotvacConsole& console) {
    EXPECT_FALSE(console.test_mode()) << "handed back to its firmware";
    EXPECT_FALSE(b.moving());
  });
}

TEST_F(SerialFleetTest, TheRobotsOwnCleanIsReportedRefusesOursAndIsStopped) {
  add_robot(1);
  start(config(), /*agents=*/false);
  // Someone pressed the robot's button.
  robots_[0]->server->with_robot(
      [](sim::BotvacBody&, sim::BotvacConsole& c) { (void)c.answer("Clean House"); });
  auto s = status(1);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->state, RobotState::Busy);
  EXPECT_EQ(s->action, RobotAction::HouseCleaning);
  EXPECT_FALSE(s->zone);
  auto ours = command([&](auto done) { backend_->clean_zone(1, kEast, std::move(done)); });
  ASSERT_FALSE(ours);
  EXPECT_EQ(ours.error().code, Errc::Rejected);
  EXPECT_NE(ours.error().message.find("its own clean"), std::string::npos);
  ASSERT_TRUE(command([&](auto done) { backend_->stop_cleaning(1, std::move(done)); }));
  s = status(1);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->state, RobotState::Idle);
  robots_[0]->server->with_robot([](sim::BotvacBody& b, sim::BotvacConsole& c) {
    EXPECT_EQ(c.ui_state(), "UIMGR_STATE_IDLE");
    EXPECT_EQ(b.brush_rpm(), 0);
    EXPECT_FALSE(b.on_base()) << "its clean took it off the base";
  });
  // Its firmware drove it: where it stands is not known to us, and we say so.
  ours = command([&](auto done) { backend_->clean_zone(1, kEast, std::move(done)); });
  ASSERT_FALSE(ours);
  EXPECT_NE(ours.error().message.find("its position is unknown: put it on its base"),
            std::string::npos)
      << ours.error().message;
}

TEST_F(SerialFleetTest, APauseHoldsOurRunWithTheMotorsOffAndAResumeGoesOn) {
  add_robot(1);
  start(config(), /*agents=*/false);
  ASSERT_TRUE(status(1));
  ASSERT_TRUE(command([&](auto done) { backend_->clean_zone(1, kEast, std::move(done)); }));
  ASSERT_TRUE(eventually([&] { return status(1) && robots_[0]->moving(); }, 20s));
  ASSERT_TRUE(command([&](auto done) { backend_->pause(1, std::move(done)); }));
  ASSERT_TRUE(eventually(
      [&] {
        auto s = status(1);
        return s && s->state == RobotState::Paused && !robots_[0]->moving();
      },
      10s));
  const sim::Pose held = robots_[0]->pose();
  for (int i = 0; i < 5; ++i) {  // its agent polls on: the watchdog is not what holds it
    ASSERT_TRUE(status(1));
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_LT(std::hypot(robots_[0]->pose().x - held.x, robots_[0]->pose().y - held.y), 1.0);
  robots_[0]->server->with_robot([](sim::BotvacBody& b, sim::BotvacConsole&) {
    EXPECT_EQ(b.brush_rpm(), 0);
    EXPECT_EQ(b.vacuum_percent(), 0);
  });
  ASSERT_TRUE(command([&](auto done) { backend_->resume(1, std::move(done)); }));
  EXPECT_TRUE(eventually(
      [&] {
        auto s = status(1);
        const sim::Pose p = robots_[0]->pose();
        return s && s->state == RobotState::Busy && std::hypot(p.x - held.x, p.y - held.y) > 100;
      },
      20s));
}

}  // namespace
}  // namespace roboclean::neato_serial
