// TaskIntake and the Planner on the real allocator in virtual time: allergen hits
// (durable urgent task, stored alert), restoring stored tasks with their ids, and scheduled tasks
// missed while robocleand was down.
#include "daemon/service/task_intake.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <ctime>

#include "agents/allergen_tasks.hpp"
#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
#include "daemon/config/config_load.hpp"
#include "daemon/service/fleet_recorder.hpp"
#include "daemon/service/planner.hpp"
#include "simulator_backend/simulator_backend.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::service;
using namespace std::chrono_literals;

class TaskIntakeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config::LoadOptions o;
    o.path = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/roboclean.sim.toml";
    o.env.state_directory = dir_.path();
    auto c = config::load_config(o);
    ASSERT_TRUE(c) << c.error().message;
    config_ = std::move(*c);
    start(store::make_memory_store());
  }
  void start(std::unique_ptr<store::Store> s) {
    intake_.reset();
    allocator_.reset();
    if (s) store_ = std::move(s);
    backend_ = std::make_unique<sim::SimulatorBackend>(
        executor_, std::make_unique<sim::SimWorld>(*config_.factory_map, config_.simulator.rates),
        Duration(1000));
    AllocatorConfig ac;
    ac.grid = &config_.factory_map->grid;
    allocator_ = std::make_unique<AllocatorAgent>(
        executor_, *backend_, bus_, std::move(*make_strategy("paper")), ac, config_.zones);
    recorder_ = std::make_unique<FleetRecorder>(executor_, *store_, hub_, metrics_);
    allocator_->add_observer(recorder_.get());  // persists every change, as in robocleand
    intake_ = std::make_unique<TaskIntake>(executor_, *allocator_, *store_, metrics_);
    ASSERT_TRUE(intake_->init());
  }

  roboclean::testing::TempDir dir_;
  config::DaemonConfig config_;
  VirtualExecutor executor_{TimePoint(std::chrono::hours(24 * 365 * 50))};
  InProcessBus bus_{executor_};
  api::Metrics metrics_;
  api::EventHub hub_;
  std::unique_ptr<store::Store> store_;
  std::unique_ptr<FleetRecorder> recorder_;
  std::unique_ptr<sim::SimulatorBackend> backend_;
  std::unique_ptr<AllocatorAgent> allocator_;
  std::unique_ptr<TaskIntake> intake_;
};

TEST_F(TaskIntakeTest, AnAllergenHitMakesAStoredUrgentTaskAndAStoredAlert) {
  // The daemon's allergen path: AllergenTasks submits through the intake, then the alert is kept.
  AllergenTasks tasks(*allocator_, {.priority = 0, .deadline = 15min},
                      [this](const TaskRequest& r) { return intake_->submit(r); });
  AllergenSighting hit{2, "wheat_flour", 0.91, executor_.now(), "nir-line2", std::nullopt, {}, {},
                       {}};
  auto decision = tasks.on_hit(hit);
  ASSERT_EQ(decision.outcome, AllergenOutcome::Submitted) << decision.error;
  auto task = allocator_->task(*decision.task);
  ASSERT_TRUE(task);
  EXPECT_EQ(task->task.origin, TaskOrigin::Allergen);
  EXPECT_EQ(task->task.priority, 0);
  EXPECT_EQ(task->task.zone, 2);
  EXPECT_EQ(task->task.deadline, hit.time + 15min);
  auto stored_task = store_->task(*decision.task);
  ASSERT_TRUE(stored_task && stored_task->has_value()) << "the allergen task must be durable";

  nir::AllergenHit seen{hit.sensor, std::nullopt, hit.zone, hit.material, hit.score, hit.time, 3};
  auto recorded = intake_->record_alert(seen, decision.task);
  ASSERT_TRUE(recorded) << recorded.error().message;
  EXPECT_GT(recorded->id, 0);
  auto alerts = store_->alerts(true, 10);
  ASSERT_EQ(alerts->size(), 1u);
  EXPECT_EQ(alerts->front().allergen, "wheat_flour");
  EXPECT_EQ(alerts->front().task, decision.task);
  EXPECT_EQ(alerts->front().zone, ZoneId{2});
  EXPECT_EQ(alerts->front().sensor, "nir-line2");
  EXPECT_THAT(metrics_.render({}, {}, 0), ::testing::HasSubstr("roboclean_allergen_hits_total 1"));
}

TEST_F(TaskIntakeTest, RestoreAnnouncesUnfinishedTasksAgainWithTheirIds) {
  TimePoint deadline = executor_.now() + 2h;
  ASSERT_TRUE(intake_->submit({2, deadline, 1, TaskOrigin::Operator, std::nullopt, "a"}));
  auto b = intake_->submit({3, deadline, 2, TaskOrigin::Schedule, std::nullopt, "b"});
  ASSERT_TRUE(b);
  ASSERT_TRUE(allocator_->cancel(b->task.id));
  // Only robot 2 may take c ("robot 2, clean line 4"): that holds after the restart too.
  auto c = intake_->submit({4, deadline, 1, TaskOrigin::Speech, std::nullopt, "c", RobotId{2}});
  ASSERT_TRUE(c);
  executor_.run_until(executor_.now() + 10s);
  // A "restart": a new allocator on the same store.
  start(nullptr);
  auto restored = intake_->restore();
  ASSERT_TRUE(restored) << restored.error().message;
  EXPECT_EQ(*restored, 2u);
  ASSERT_TRUE(allocator_->task(1));
  EXPECT_FALSE(allocator_->task(b->task.id));
  EXPECT_EQ(allocator_->task(c->task.id)->note, "c");
  EXPECT_EQ(allocator_->task(c->task.id)->requested, RobotId{2});
  EXPECT_EQ(allocator_->task(1)->requested, std::nullopt);
  auto next = intake_->submit({2, deadline, 1, TaskOrigin::Operator, std::nullopt, "d"});
  ASSERT_TRUE(next);
  EXPECT_EQ(next->task.id, 4);
}

int32_t local_minutes(TimePoint t) {
  std::time_t c = std::chrono::system_clock::to_time_t(
      std::chrono::system_clock::time_point(t.time_since_epoch()));
  std::tm local{};
  localtime_r(&c, &local);
  return local.tm_hour * 60 + local.tm_min;
}

TEST_F(TaskIntakeTest, ScheduledTasksMissedWhileDownAreMadeOnceIfTheirDeadlineIsAhead) {
  const TimePoint now = executor_.now();
  config::ScheduleEntry missed{"Line 2", {local_minutes(now - 30min)}, 2h, 2};
  config::ScheduleEntry too_late{"Packing aisle", {local_minutes(now - 3h)}, 2h, 2};
  Planner planner(executor_, *allocator_, *intake_);
  planner.configure({missed, too_late}, {});

  EXPECT_EQ(planner.catch_up(*store_), 1u);
  store::TaskFilter filter;
  filter.origin = TaskOrigin::Schedule;
  auto made = store_->tasks(filter);
  ASSERT_TRUE(made);
  ASSERT_EQ(made->size(), 1u);
  EXPECT_EQ(made->front().task.zone, 2);
  TimePoint when = last_time_of_day(now, missed.minutes[0]);
  EXPECT_LE(now - when, 31min);
  EXPECT_EQ(made->front().task.deadline, when + 2h);
  EXPECT_NE(made->front().note.find("made late"), std::string::npos);

  // Restarted again: the store shows the task was made, so nothing is made twice.
  EXPECT_EQ(planner.catch_up(*store_), 0u);
}

TEST_F(TaskIntakeTest, OccurrencesOfATimeOfDayAreTheNextAndTheLastOne) {
  const TimePoint now = executor_.now();
  int32_t minutes = local_minutes(now + 90min);
  TimePoint next = next_time_of_day(now, minutes);
  TimePoint last = last_time_of_day(now, minutes);
  EXPECT_GT(next, now);
  EXPECT_LE(next - now, 91min);
  EXPECT_LE(last, now);
  EXPECT_GE(next - last, 23h);  // a day apart, give or take a DST shift
  EXPECT_LE(next - last, 25h);
}

}  // namespace
