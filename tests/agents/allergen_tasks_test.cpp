#include "agents/allergen_tasks.hpp"

#include <gtest/gtest.h>

#include "tests/agents/fake_fleet.hpp"

namespace roboclean {
namespace {

Zone zone(ZoneId id) {
  Zone z;
  z.id = id;
  z.name = "Line " + std::to_string(id);
  return z;
}

AllergenSighting sighting(ZoneId z, int64_t minute = 0) {
  return {z,       "peanut_flour", 0.97, TimePoint{std::chrono::minutes(minute)},
          "nir-1", RobotId{2},     {},   {},
          {}};
}

class AllergenTasksTest : public ::testing::Test {
 protected:
  void SetUp() override { fleet_.zone_list = {zone(5), zone(6)}; }
  testing::FakeFleet fleet_;
};

TEST_F(AllergenTasksTest, HitBecomesAnUrgentAllergenTask) {
  AllergenTasks tasks(fleet_, {.priority = 0, .deadline = std::chrono::minutes(10)});
  auto d = tasks.on_hit(sighting(5, 60));
  ASSERT_EQ(d.outcome, AllergenOutcome::Submitted);
  ASSERT_EQ(fleet_.submitted.size(), 1u);
  const TaskRequest& r = fleet_.submitted[0];
  EXPECT_EQ(r.zone, 5);
  EXPECT_EQ(r.priority, 0);
  EXPECT_EQ(r.origin, TaskOrigin::Allergen);
  EXPECT_EQ(r.deadline, TimePoint{std::chrono::minutes(70)});
  EXPECT_NE(r.note.find("peanut_flour"), std::string::npos);
  EXPECT_NE(r.note.find("robot 2"), std::string::npos);
  EXPECT_EQ(tasks.pending(5), d.task);
}

TEST_F(AllergenTasksTest, NoFloodingWhileTheZoneTaskIsPending) {
  AllergenTasks tasks(fleet_, {});
  auto first = tasks.on_hit(sighting(5));
  for (int i = 0; i < 5; ++i) {
    auto again = tasks.on_hit(sighting(5, i));
    EXPECT_EQ(again.outcome, AllergenOutcome::AlreadyPending);
    EXPECT_EQ(again.task, first.task);
  }
  fleet_.change(*first.task, TaskState::Running);  // still pending
  EXPECT_EQ(tasks.on_hit(sighting(5)).outcome, AllergenOutcome::AlreadyPending);
  EXPECT_EQ(tasks.on_hit(sighting(6)).outcome, AllergenOutcome::Submitted);  // other zone
  EXPECT_EQ(fleet_.submitted.size(), 2u);

  fleet_.change(*first.task, TaskState::Done);
  EXPECT_FALSE(tasks.pending(5));
  auto next = tasks.on_hit(sighting(5));
  EXPECT_EQ(next.outcome, AllergenOutcome::Submitted);
  EXPECT_NE(next.task, first.task);
  EXPECT_EQ(fleet_.submitted.size(), 3u);
}

// Containment: the cells a spill was seen on are held out of routes until its task ends.
TEST_F(AllergenTasksTest, TheCellsASpillWasSeenOnAreHeldUntilItsTaskEnds) {
  std::map<TaskId, std::vector<Cell>> held;
  std::vector<TaskId> released;
  AllergenTasks tasks(fleet_, {}, {},
                      {[&](TaskId t, const std::vector<Cell>& cells) { held[t] = cells; },
                       [&](TaskId t) { released.push_back(t); }});
  AllergenSighting hit = sighting(5);
  hit.cell = Cell{3, 4};
  auto d = tasks.on_hit(hit);
  ASSERT_EQ(d.outcome, AllergenOutcome::Submitted);
  EXPECT_EQ(held[*d.task], (std::vector<Cell>{{3, 4}}));
  hit.cell = Cell{4, 4};  // the robot drives on over the powder
  EXPECT_EQ(tasks.on_hit(hit).outcome, AllergenOutcome::AlreadyPending);
  (void)tasks.on_hit(hit);  // the same cell again changes nothing
  EXPECT_EQ(held[*d.task], (std::vector<Cell>{{3, 4}, {4, 4}}));
  EXPECT_TRUE(released.empty());
  (void)tasks.on_hit(sighting(6));  // seen nowhere in particular: nothing to hold
  EXPECT_EQ(held.size(), 1u);
  fleet_.change(*d.task, TaskState::Running);
  EXPECT_TRUE(released.empty()) << "held while it is being cleaned";
  fleet_.change(*d.task, TaskState::Done);
  EXPECT_EQ(released, (std::vector<TaskId>{*d.task}));
}

TEST_F(AllergenTasksTest, FailedOrCancelledTaskFreesTheZone) {
  AllergenTasks tasks(fleet_, {});
  auto a = tasks.on_hit(sighting(5));
  fleet_.change(*a.task, TaskState::Failed);
  auto b = tasks.on_hit(sighting(5));
  ASSERT_EQ(b.outcome, AllergenOutcome::Submitted);
  fleet_.records[*b.task].task.state = TaskState::Cancelled;  // the notification was missed
  EXPECT_EQ(tasks.on_hit(sighting(5)).outcome, AllergenOutcome::Submitted);
}

TEST_F(AllergenTasksTest, TheSensorsPriorityAndDeadlineWinAndTheSubmitHookIsUsed) {
  std::vector<TaskRequest> through_hook;
  AllergenTasks tasks(fleet_, {.priority = 0, .deadline = std::chrono::minutes(10)},
                      [&](const TaskRequest& r) {
                        through_hook.push_back(r);
                        return fleet_.submit(r);
                      });
  AllergenSighting s = sighting(5, 60);
  s.priority = 1;
  s.deadline = std::chrono::minutes(3);
  ASSERT_EQ(tasks.on_hit(s).outcome, AllergenOutcome::Submitted);
  ASSERT_EQ(through_hook.size(), 1u);
  EXPECT_EQ(through_hook[0].priority, 1);
  EXPECT_EQ(through_hook[0].deadline, TimePoint{std::chrono::minutes(63)});
  EXPECT_EQ(fleet_.submitted.size(), 1u);
}

TEST_F(AllergenTasksTest, UnknownZoneIsAnErrorNotACrash) {
  AllergenTasks tasks(fleet_, {});
  auto d = tasks.on_hit(sighting(42));
  EXPECT_EQ(d.outcome, AllergenOutcome::Failed);
  EXPECT_NE(d.error.find("zone 42"), std::string::npos) << d.error;
  EXPECT_FALSE(tasks.pending(42));
}

TEST_F(AllergenTasksTest, UnregistersItself) {
  {
    AllergenTasks tasks(fleet_, {});
    EXPECT_EQ(fleet_.observers.size(), 1u);
  }
  EXPECT_TRUE(fleet_.observers.empty());
}

}  // namespace
}  // namespace roboclean
