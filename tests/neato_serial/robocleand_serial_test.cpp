// The real robocleand on backend.kind = "neato_serial" against emulated Botvacs on ptys (in this
// process, so that the test sees each robot's true pose): a task added through the control API
// is auctioned, swept on our own navigation and done, the robot docked again; and robocleand
// killed with SIGKILL in the middle of a move leaves the robot stopped within half a metre.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/neato_serial/emulated_robot.hpp"
#include "tests/support/bundled_map.hpp"
#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/process.hpp"
#include "tests/support/sim_serve.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// Nine cells east of robot 1's base (3, 7) on the bundled factory.
const Rect kTrial{5, 4, 8, 7};

class RobocleandSerialTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (RobotId id : {1, 2}) {
      auto r = EmulatedRobot::open(map_, id, dir_ / ("botvac-" + std::to_string(id)));
      ASSERT_TRUE(r) << r.error().message;
      robots_.push_back(std::move(*r));
    }
    dir_.write("zones.toml", "[[zones]]\nid = 60\nname = \"Trial\"\nrect = [5, 4, 8, 7]\n");
    config_ = dir_.write("roboclean.toml",
                         "config_version = 1\n[backend]\nkind = \"neato_serial\"\n"
                         "[[backend.neato_serial.robots]]\ndevice = \"" +
                             robots_[0]->link +
                             "\"\n"
                             "[[backend.neato_serial.robots]]\ndevice = \"" +
                             robots_[1]->link +
                             "\"\n"
                             "[backend.neato_serial]\nwatchdog = \"3s\"\n"
                             "[factory]\nmap = \"" +
                             source_path("config/factory.map") + "\"\nzones_file = \"" +
                             (dir_ / "zones.toml") +
                             "\"\n"
                             "[fleet]\npoll_interval = \"300ms\"\nbid_timeout = \"2s\"\n"
                             "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
                             (dir_ / "api.sock") +
                             "\"\n"
                             "[paths]\nstate_dir = \"" +
                             (dir_ / "state") + "\"\n");
    daemon_ = std::make_unique<DaemonProcess>(config_, dir_.path());
    ASSERT_THAT(daemon_->start_ready(scaled(20s)), HasSubstr("READY=1")) << daemon_->output();
    api_ = unix_client(dir_ / "api.sock");
    token_ = whole_file(dir_ / "state/api-token");
    while (!token_.empty() && token_.back() == '\n')
      token_.pop_back();
  }

  int64_t add_task() {
    auto r = api_->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token_}},
                        json{{"zone", 60}}.dump(), "application/json");
    EXPECT_TRUE(r && r->status == 201) << (r ? r->body : "no answer") << daemon_->output();
    return r && r->status == 201 ? json::parse(r->body)["id"].get<int64_t>() : 0;
  }
  // What the daemon says of its robots and what it logged: for a failure's message.
  std::string story() {
    auto r = api_->Get("/api/v1/robots");
    return "robots: " + (r ? r->body : std::string("no answer")) + "\n" + daemon_->output();
  }
  json task_json(int64_t task) {
    auto r = api_->Get("/api/v1/tasks/" + std::to_string(task));
    if (!r || r->status != 200) return json::object();
    json t = json::parse(r->body, nullptr, false);
    return t.is_object() ? t : json::object();
  }
  std::string state(int64_t task) { return task_json(task).value("state", ""); }
  // The emulated robot the task went to, whichever won the auction (timing decides between
  // two robots whose bids are close), or null before it is awarded.
  EmulatedRobot* robot_of(int64_t task) {
    const json t = task_json(task);
    if (!t.contains("robot") || !t["robot"].is_number_integer()) return nullptr;
    const auto id = t["robot"].get<int64_t>();
    return id >= 1 && id <= int64_t(robots_.size()) ? robots_[size_t(id - 1)].get() : nullptr;
  }

  TempDir dir_;
  FactoryMap map_ = bundled_factory_map();
  std::vector<std::unique_ptr<EmulatedRobot>> robots_;
  std::string config_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<httplib::Client> api_;
  std::string token_;
};

TEST_F(RobocleandSerialTest, ATaskFromTheApiIsSweptAndTheRobotDocks) {
  const int64_t task = add_task();
  ASSERT_TRUE(eventually([&] { return state(task) == "done"; }, 180s)) << state(task) << "\n"
                                                                       << story();
  EmulatedRobot* robot = robot_of(task);
  ASSERT_NE(robot, nullptr) << story();
  EXPECT_GE(robot->covered(kTrial, map_.grid), 0.95);
  EXPECT_TRUE(eventually([&] { return robot->on_base(); }, 60s)) << daemon_->output();
  EXPECT_THAT(daemon_->output(), HasSubstr("zone 60 swept"));
}

TEST_F(RobocleandSerialTest, KilledMidMoveTheRobotStopsWithinHalfAMetre) {
  const int64_t task = add_task();
  EmulatedRobot* robot = nullptr;
  ASSERT_TRUE(eventually(
      [&] {
        robot = state(task) == "running" ? robot_of(task) : nullptr;
        return robot && robot->moving();
      },
      90s))
      << state(task) << "\n"
      << story();
  daemon_->kill(SIGKILL);
  const sim::Pose at_kill = robot->pose();
  std::this_thread::sleep_for(3s);
  const sim::Pose after = robot->pose();
  EXPECT_FALSE(robot->moving());
  EXPECT_LE(std::hypot(after.x - at_kill.x, after.y - at_kill.y), 500.0);
  std::this_thread::sleep_for(1s);
  const sim::Pose later = robot->pose();
  EXPECT_LT(std::hypot(later.x - after.x, later.y - after.y), 1.0) << "still going";
}

}  // namespace
}  // namespace roboclean::testing
