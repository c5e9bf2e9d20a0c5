// The Valetudo backend under the real contract net: the allocator and its robot agents on a
// real executor, the backend's libcurl client and state streams, and the `sim valetudo`
// stand-in over the simulator. A task is auctioned, cleaned and done; a robot that goes home to
// recharge in the middle of a run keeps its task; a robot lost mid-run hands its task back after
// the hold, and the other robot cleans the zone.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/real_executor.hpp"
#include "simulator_backend/on_loop.hpp"
#include "tests/valetudo/stand_in.hpp"
#include "valetudo_client/valetudo_backend.hpp"

namespace roboclean::valetudo {
namespace {

using roboclean::testing::eventually;
using roboclean::testing::scaled;
using sim::run_on;
using namespace std::chrono_literals;
using namespace stand_in;

// Every task change, as the agents' executor reports it (read there too, through run_on).
struct Ledger final : FleetObserver {
  std::map<TaskId, std::vector<TaskState>> history;
  std::map<TaskId, std::set<RobotId>> holders;
  void on_task_changed(const TaskRecord& r) override {
    history[r.task.id].push_back(r.task.state);
    if (r.robot) holders[r.task.id].insert(*r.robot);
  }
};

class ValetudoFleetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    factory_ = two_robot_floor();
    sim_loop_.start_thread();
    agents_loop_.start_thread();
  }
  void TearDown() override {
    if (allocator_) run_on(agents_loop_, [this] { allocator_.reset(); });
    agents_loop_.stop();
    backend_.reset();
    if (server_) server_->stop();
    sim_loop_.stop();
  }

  void start(sim::SimulatorConfig world = {}) {
    sim::ValetudoServerOptions so;
    so.keep_alive_seconds = 1;
    // Well inside the client's idle timeout, as Valetudo's 5 s are inside our 15 s.
    so.stream_keep_alive = std::min(so.stream_keep_alive, Duration{500});
    sim_ = std::make_unique<sim::SimulatorBackend>(
        sim_loop_, std::make_unique<sim::SimWorld>(*factory_, world), Duration{100});
    sim_loop_.post([this] { sim_->start(); });
    server_ = std::make_unique<sim::ValetudoServer>(sim_loop_, *sim_, so);
    ASSERT_TRUE(server_->start());
    const ValetudoBackendConfig config = stand_in_config(*server_, factory_, so);
    curl_ = stand_in_curl(config);
    backend_ = std::make_unique<ValetudoBackend>(agents_loop_, config, *curl_.transport,
                                                 *curl_.events, neato::Environment::system());
    AllocatorConfig ac;
    ac.agent.poll_interval = Duration{200};
    ac.agent.bid_timeout = scaled(1s);
    ac.agent.lost_run_hold = hold_;
    ac.grid = &factory_->grid;
    run_on(agents_loop_, [&] {
      allocator_ = std::make_unique<AllocatorAgent>(agents_loop_, *backend_, bus_,
                                                    *make_strategy("recontract"), ac,
                                                    std::vector<Zone>{kWest, kEast});
      allocator_->add_observer(&ledger_);
      backend_->start();
      allocator_->start();
    });
    // Both robots bid from the first auction on.
    ASSERT_TRUE(eventually(
        [&] {
          return run_on(agents_loop_, [&] {
            auto robots = allocator_->robots();
            return robots.size() == 2 && robots[0].online && robots[1].online;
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
  template <class F>
  auto in_world(F&& f) {
    return run_on(sim_loop_, [&] { return f(sim_->world()); });
  }
  std::string story(TaskId id) {
    return run_on(agents_loop_, [&] {
      std::string s;
      for (TaskState t : ledger_.history[id])
        s += std::string(to_string(t)) + " ";
      return s;
    });
  }

  std::shared_ptr<const FactoryMap> factory_;
  Duration hold_ = std::chrono::hours(2);
  RealExecutor sim_loop_;
  RealExecutor agents_loop_;
  std::unique_ptr<sim::SimulatorBackend> sim_;
  std::unique_ptr<sim::ValetudoServer> server_;
  StandInCurl curl_;
  std::unique_ptr<ValetudoBackend> backend_;
  InProcessBus bus_{agents_loop_};
  Ledger ledger_;
  std::unique_ptr<AllocatorAgent> allocator_;
};

TEST_F(ValetudoFleetTest, ATaskIsAuctionedCleanedAndDoneByTheNearestRobot) {
  start();
  const TaskId id = submit(kWest);
  ASSERT_TRUE(reaches(id, TaskState::Done, 60s)) << story(id);
  EXPECT_EQ(task(id)->robot, RobotId{1});  // its base (0, 0) is by the west zone
  EXPECT_TRUE(in_world([](const sim::SimWorld& w) {
    for (int32_t y = kWest.rect.y0; y < kWest.rect.y1; ++y)
      for (int32_t x = kWest.rect.x0; x < kWest.rect.x1; ++x)
        if (w.cleaned_at(w.grid().index({x, y})) < 0) return false;
    return true;
  }));
}

TEST_F(ValetudoFleetTest, ARobotThatRechargesInTheMiddleOfARunKeepsItsTask) {
  sim::SimulatorConfig world;
  world.drain_per_clean_step = 1.5;  // 15 % a cell (ten steps): the nine cells take two legs
  world.charge_per_step = 25.0;
  start(world);
  const TaskId id = submit(kWest);
  ASSERT_TRUE(reaches(id, TaskState::Done, 90s)) << story(id);
  EXPECT_GE(in_world([](const sim::SimWorld& w) { return w.stats(1).recharges; }), 1);
  // Docked with the job open ("docked", flag "resumable") is still the run: one robot, and the
  // task never handed back.
  EXPECT_EQ(run_on(agents_loop_, [&] { return ledger_.holders[id]; }), std::set<RobotId>{1});
  EXPECT_EQ(story(id), "queued announced allocated running done ");
}

TEST_F(ValetudoFleetTest, ARobotLostMidRunHandsItsTaskBackAndTheOtherRobotCleansTheZone) {
  hold_ = scaled(3s);
  start();
  const TaskId id = submit(kWest);
  ASSERT_TRUE(reaches(id, TaskState::Running, 30s)) << story(id);
  ASSERT_EQ(task(id)->robot, RobotId{1});
  server_->set_reachable(1, false);  // its Wi-Fi is gone; the robot itself goes on
  ASSERT_TRUE(reaches(id, TaskState::Done, 90s)) << story(id);
  EXPECT_EQ(task(id)->robot, RobotId{2});
  EXPECT_EQ(run_on(agents_loop_, [&] { return ledger_.holders[id]; }), (std::set<RobotId>{1, 2}));
}

}  // namespace
}  // namespace roboclean::valetudo
