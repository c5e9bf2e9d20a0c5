// Urgent work first (docs/architecture.md, "Urgent work"): an urgent task takes a busy robot,
// whose routine run is suspended and later resumed where it stopped; the rules that keep
// operators in charge; and a task that would be late behind a busy robot moves to a free one.
// On the simulator in virtual time, with the one-robot-per-task checker running throughout.
#include "tests/agents/contract_net_fixture.hpp"

namespace roboclean::testing {
namespace {

constexpr int kRoutine = 2;
constexpr int kUrgent = 0;

class Preemption : public ContractNet {
 protected:
  // Three routine tasks, one per robot, each under way with a few cells swept.
  std::vector<TaskId> busy_fleet(int priority = kRoutine, int64_t deadline = 36000) {
    std::vector<TaskId> routine = {submit(1, priority, deadline), submit(2, priority, deadline),
                                   submit(3, priority, deadline)};
    run_checked(60);
    for (TaskId t : routine)
      EXPECT_EQ(record(t).task.state, TaskState::Running) << "task " << t;
    return routine;
  }
  bool ever(TaskId t, TaskState s) {
    const auto& h = ledger_.history[t];
    return std::find(h.begin(), h.end(), s) != h.end();
  }
  int64_t cells_cleaned() {
    int64_t n = 0;
    for (RobotId r = 1; r <= 3; ++r)
      n += world().stats(r).cleaned_cells;
    return n;
  }
  void pause(RobotId r) {
    allocator_->command_robot(r, RobotCommand::Pause, "test",
                              [](Result<void> ok) { EXPECT_TRUE(ok) << ok.error().message; });
    run(1);
  }
};

TEST_F(Preemption, AnUrgentTaskSuspendsABusyRobotWhichResumesWhereItStopped) {
  build("finish_time");
  std::vector<TaskId> routine = busy_fleet();
  TaskId urgent = submit(4, kUrgent, 400);
  run_checked(4);  // the auction (bid timeout 2 s) and one poll
  std::optional<TaskId> suspended;
  for (TaskId t : routine) {
    if (record(t).task.state == TaskState::Suspended) suspended = t;
  }
  ASSERT_TRUE(suspended) << "no routine run was suspended for the urgent task";
  TaskRecord s = record(*suspended);
  EXPECT_EQ(s.suspensions, 1);
  EXPECT_GE(s.swept, 3) << "what was swept before the stop is kept";
  EXPECT_EQ(record(urgent).robot, s.robot) << "the suspended robot took the urgent task";
  run_checked(5000);
  expect_all_done_once();
  EXPECT_LE(*record(urgent).finished, record(urgent).task.deadline) << "urgent task late";
  EXPECT_LT(*record(urgent).finished, *record(*suspended).finished);
  // Four zones of 12 cells each; a restarted zone would sweep its first cells again. The swept
  // count is the last poll's, so at most one cell is cleaned twice.
  EXPECT_GE(cells_cleaned(), 48);
  EXPECT_LE(cells_cleaned(), 49);
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
}

TEST_F(Preemption, TheBidOfTheSuspendingRobotIsItsTimeFromWhereItIs) {
  build("finish_time");
  busy_fleet();
  TaskId urgent = submit(4, kUrgent, 400);
  run_checked(4);
  ASSERT_FALSE(ledger_.auctions.empty());
  const AuctionRecord& a = ledger_.auctions.back();
  ASSERT_EQ(a.task, urgent);
  ASSERT_TRUE(a.winner);
  for (const Bid& b : a.bids) {
    ASSERT_TRUE(b.value) << "robot " << b.robot << " refused";
    // From where it stands, the bottom row (12 cells, 120 steps) is a few steps away; finishing
    // its own zone first (half of it left, 60 steps or more) would come on top.
    EXPECT_LT(*b.value, 150) << "robot " << b.robot << " bid as if it finished its run first";
  }
}

TEST_F(Preemption, AnUrgentTaskNeverSuspendsAnotherUrgentTask) {
  build("finish_time");
  std::vector<TaskId> first = busy_fleet(kUrgent);
  TaskId second = submit(4, kUrgent, 400);
  run_checked(5000);
  for (TaskId t : first)
    EXPECT_FALSE(ever(t, TaskState::Suspended)) << "urgent task " << t << " was suspended";
  EXPECT_FALSE(ever(second, TaskState::Suspended));
  expect_all_done_once();
}

TEST_F(Preemption, ARobotAnOperatorPausedIsNeverTaken) {
  build("finish_time");
  std::vector<TaskId> routine = busy_fleet();
  for (RobotId r = 1; r <= 3; ++r)
    pause(r);
  submit(4, kUrgent, 400);
  run_checked(30);
  for (TaskId t : routine) {
    EXPECT_EQ(record(t).task.state, TaskState::Running) << "task " << t;
    EXPECT_FALSE(ever(t, TaskState::Suspended)) << "task " << t;
  }
}

TEST_F(Preemption, AnUninterruptibleTaskIsNeverSuspended) {
  build("finish_time");
  std::vector<TaskId> routine = busy_fleet();
  for (TaskId t : routine)
    ASSERT_TRUE(allocator_->set_interruptible(t, false));
  submit(4, kUrgent, 400);
  run_checked(5000);
  for (TaskId t : routine)
    EXPECT_FALSE(ever(t, TaskState::Suspended)) << "task " << t;
  expect_all_done_once();
}

TEST_F(Preemption, ATaskSuspendedTheMostTimesRunsToItsEnd) {
  config_.agent.preempt.max_suspensions = 1;
  build("finish_time");
  (void)world().set_online(2, false);  // robot 1 alone takes the work
  (void)world().set_online(3, false);
  run(10);
  TaskId routine = submit(3, kRoutine, 36000);
  run_checked(60);
  ASSERT_EQ(record(routine).task.state, TaskState::Running);
  TaskId first = submit(4, kUrgent, 600);
  run_checked(4);
  ASSERT_EQ(record(routine).task.state, TaskState::Suspended);
  for (int i = 0; i < 2000 && record(routine).task.state != TaskState::Running; ++i)
    run_checked(1);
  ASSERT_EQ(record(first).task.state, TaskState::Done);
  ASSERT_EQ(record(routine).task.state, TaskState::Running) << "resumed after the urgent task";
  run_checked(20);
  submit(1, kUrgent, 600);
  run_checked(10);
  EXPECT_EQ(record(routine).task.state, TaskState::Running) << "suspended a second time";
  EXPECT_EQ(record(routine).suspensions, 1);
  run_checked(5000);
  expect_all_done_once();
}

TEST_F(Preemption, PreemptNeverLetsTheUrgentTaskWaitAsThePaperDoes) {
  config_.agent.preempt.enabled = false;
  build("finish_time");
  std::vector<TaskId> routine = busy_fleet();
  TaskId urgent = submit(4, kUrgent, 400);
  run_checked(10);
  EXPECT_EQ(record(urgent).task.state, TaskState::Allocated);
  run_checked(5000);
  for (TaskId t : routine)
    EXPECT_FALSE(ever(t, TaskState::Suspended)) << "task " << t;
  expect_all_done_once();
}

// preempt_min_gain: a run is stopped only when that gets the urgent zone clean at least so much
// sooner. Here stopping saves a minute or two: a 30 s minimum still stops a run, 10 min does not.
TEST_F(Preemption, ARunIsStoppedOnlyWhenThatSavesAtLeastTheMinimumGain) {
  config_.agent.preempt.min_gain = std::chrono::seconds(30);
  build("finish_time");
  std::vector<TaskId> routine = busy_fleet();
  submit(4, kUrgent, 1200);
  run_checked(4);
  EXPECT_EQ(std::count_if(routine.begin(), routine.end(),
                          [&](TaskId t) { return record(t).task.state == TaskState::Suspended; }),
            1);
}

// The default minimum gain (10 minutes) holds back only a stop that would make the stopped
// task late: these routine runs have hours to spare, so the nearest is stopped at once.
TEST_F(Preemption, ARunThatKeepsItsDeadlineIsStoppedForAnyGain) {
  ASSERT_EQ(config_.agent.preempt.min_gain, std::chrono::minutes(10));
  build("finish_time");
  std::vector<TaskId> routine = busy_fleet();
  TaskId urgent = submit(4, kUrgent, 1200);
  run_checked(10);
  EXPECT_EQ(record(urgent).task.state, TaskState::Running);
  run_checked(5000);
  EXPECT_EQ(std::count_if(routine.begin(), routine.end(),
                          [&](TaskId t) { return ever(t, TaskState::Suspended); }),
            1);
  expect_all_done_once();
}

// Routine runs due 200 s after they start: each ends on time (about 125 s) unless it is
// stopped for the urgent zone (about 130 s more). Stopping one would make it late, and would get
// the urgent zone clean less than 10 minutes sooner: the urgent task waits.
TEST_F(Preemption, AGainBelowTheMinimumLetsTheUrgentTaskWaitForTheRunToEnd) {
  config_.agent.preempt.min_gain = std::chrono::minutes(10);
  build("finish_time");
  std::vector<TaskId> routine = busy_fleet(kRoutine, 200);
  TaskId urgent = submit(4, kUrgent, 1200);
  run_checked(10);
  EXPECT_EQ(record(urgent).task.state, TaskState::Allocated);
  run_checked(5000);
  for (TaskId t : routine)
    EXPECT_FALSE(ever(t, TaskState::Suspended)) << "task " << t;
  expect_all_done_once();
  EXPECT_LE(*record(urgent).finished, record(urgent).task.deadline) << "urgent task late";
}

// With the paper's bids and no preemption, the urgent task goes behind a busy robot. When
// another robot becomes free first, the task is offered again and moves to it.
TEST_F(Preemption, AFreeRobotTakesATaskThatWouldBeLateBehindABusyOne) {
  config_.agent.preempt.enabled = false;
  build("paper");
  ASSERT_TRUE(allocator_->add_zone({5, "nook", {}, Rect{5, 1, 7, 2}}));  // two cells by base 2
  TaskId small = submit(5, kRoutine, 36000);
  submit(1, kRoutine, 36000);
  submit(3, kRoutine, 36000);
  run_checked(20);
  TaskId urgent = submit(2, kUrgent, 200);  // too soon behind another 12-cell zone
  run_checked(4);
  ASSERT_EQ(record(urgent).task.state, TaskState::Allocated);
  RobotId first_holder = *record(urgent).robot;
  run_checked(3000);
  expect_all_done_once();
  EXPECT_EQ(record(urgent).robot, record(small).robot)
      << "the robot that became free first took the urgent task";
  EXPECT_NE(record(urgent).robot, first_holder);
  bool reoffered =
      std::any_of(ledger_.auctions.begin(), ledger_.auctions.end(),
                  [&](const AuctionRecord& a) { return a.task == urgent && a.held_by; });
  EXPECT_TRUE(reoffered);
}

// Recontracting moves a suspended task like an allocated one: while its robot cleans the
// urgent zone, a free robot takes it over and goes on from where it was stopped.
TEST_F(Preemption, RecontractingHandsASuspendedTaskToAFreeRobot) {
  build("recontract");
  TaskId routine = submit(1, kRoutine, 36000);
  run_checked(60);
  ASSERT_EQ(record(routine).task.state, TaskState::Running);
  RobotId first = *record(routine).robot;
  TaskId urgent = submit(4, kUrgent, 400);
  run_checked(6);
  EXPECT_EQ(record(urgent).robot, first) << "the nearest robot stopped its run for it";
  EXPECT_TRUE(ever(routine, TaskState::Suspended));
  run_checked(5000);
  expect_all_done_once();
  EXPECT_NE(record(routine).robot, first) << "a free robot took the suspended task";
  EXPECT_LE(cells_cleaned(), 24 + 1) << "resumed where it stopped, not swept again";
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
}

TEST_F(Preemption, ASuspendedTaskSurvivesARestartOnceAndIsNotDoubled) {
  build("finish_time");
  std::vector<TaskId> routine = busy_fleet();
  submit(4, kUrgent, 400);
  run_checked(4);
  std::optional<TaskId> suspended;
  for (TaskId t : routine) {
    if (record(t).task.state == TaskState::Suspended) suspended = t;
  }
  ASSERT_TRUE(suspended);
  int32_t swept = record(*suspended).swept;
  crash_and_restart(5);
  EXPECT_EQ(record(*suspended).task.state, TaskState::Suspended);
  EXPECT_EQ(record(*suspended).swept, swept);
  run_checked(6000);
  expect_all_done_once();
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
}

}  // namespace
}  // namespace roboclean::testing
