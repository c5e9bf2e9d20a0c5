// One robot per task, always: after a restart of robocleand, after a lost link and after a start
// command whose reply went missing, a task that may be running is checked against its robot
// before anything else happens to it. The invariant checked throughout: no robot works on a zone
// for which it holds no open task (so no second robot is sent to a task that is being done).
#include <gmock/gmock.h>

#include "tests/agents/contract_net_fixture.hpp"

namespace roboclean::testing {
namespace {

TEST_F(ContractNet, ARestartAdoptsATaskItsRobotIsStillCleaning) {
  build();
  TaskId t = submit(3);
  run_checked(40);
  ASSERT_EQ(record(t).task.state, TaskState::Running);
  crash_and_restart(5);
  EXPECT_EQ(record(t).task.state, TaskState::Running);
  EXPECT_EQ(record(t).robot, 1);
  run_checked(2000);
  expect_all_done_once();
  EXPECT_EQ(record(t).robot, 1);
  EXPECT_EQ(record(t).auctions, 1) << "an adopted task is not auctioned again";
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
  EXPECT_EQ(orphan_seconds_, 0);
  EXPECT_EQ(world().stats(1).runs_completed, 1);
}

TEST_F(ContractNet, ARunThatEndedWhileRobocleandWasDownCountsWhenTheRobotSaysSo) {
  build();
  TaskId t = submit(3);
  run_checked(40);
  crash_and_restart(3000);  // the robot finishes and docks meanwhile
  run_checked(100);
  expect_all_done_once();
  EXPECT_EQ(record(t).auctions, 1);
  EXPECT_EQ(world().stats(1).runs_completed, 1);
}

TEST_F(ContractNet, ARobotFoundStoppedAfterARestartLosesItsTaskToTheAuction) {
  build();
  TaskId t = submit(3);
  run_checked(40);
  // Stopped by hand and sent back to its base while robocleand is down.
  ASSERT_TRUE(world().stop(1));
  ASSERT_TRUE(world().send_to_base(1));
  crash_and_restart();
  run_checked(3000);
  expect_all_done_once();
  EXPECT_GE(record(t).auctions, 2) << "re-queued, not taken as done";
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
  EXPECT_EQ(orphan_seconds_, 0);
}

TEST_F(ContractNet, ARobotCleaningAnotherZoneThanItsTaskIsStoppedAfterARestart) {
  build();
  TaskId t = submit(3);
  run_checked(40);
  // While robocleand is down, someone sends robot 1 to zone 1 instead.
  ASSERT_TRUE(world().stop(1));
  ASSERT_TRUE(world().clean_zone(1, Zone{1, "left", {}, Rect{0, 2, 4, 5}}));
  crash_and_restart();
  run(3);
  EXPECT_NE(world().zone(1), std::optional<ZoneId>(1)) << "robot 1 was stopped";
  run_checked(3000);
  expect_all_done_once();
  EXPECT_GE(record(t).auctions, 2);
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
  EXPECT_EQ(orphan_seconds_, 0);
}

TEST_F(ContractNet, ATaskWhoseRobotIsNeverFoundAgainIsRequeuedAfterTheHold) {
  config_.agent.lost_run_hold = seconds(600);
  build();
  TaskId t = submit(3);
  run_checked(40);
  ASSERT_TRUE(world().set_online(1, false));  // and it never comes back
  run_checked(500);
  EXPECT_EQ(record(t).robot, 1) << "held while its run may go on";
  run_checked(2000);
  EXPECT_EQ(record(t).task.state, TaskState::Done);
  EXPECT_NE(record(t).robot, 1);
  EXPECT_EQ(ledger_.done[t], 1);
}

TEST_F(ContractNet, AStartWhoseReplyWasLostIsFoundRunningAndNotSentTwice) {
  build();
  faulty_->lose_next_clean_reply = true;
  TaskId t = submit(3);
  run_checked(2000);
  expect_all_done_once();
  EXPECT_EQ(faulty_->clean_commands, 1);
  EXPECT_EQ(world().stats(1).runs_completed, 1);
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
  EXPECT_EQ(orphan_seconds_, 0);
  EXPECT_EQ(record(t).robot, 1);
}

TEST_F(ContractNet, AStartEveryRobotRefusesFailsWithItsReasonInsteadOfLoopingForever) {
  build();
  faulty_->refuse_cleans = true;
  TaskId t = submit(3);
  run(3600);
  EXPECT_EQ(record(t).task.state, TaskState::Failed);
  EXPECT_THAT(record(t).note, ::testing::HasSubstr("no boundary for zone 3"));
  EXPECT_LE(record(t).auctions, 21);
  EXPECT_LE(faulty_->clean_commands, 21);
}

TEST_F(ContractNet, ASlowBackendGetsOnePollPerRobotAtATime) {
  build();
  run(5);
  int before = faulty_->status_queries;
  faulty_->hold_status = true;
  run(60);
  // Each of the three robots was asked once more, then its due polls were skipped.
  EXPECT_EQ(faulty_->status_queries - before, 3);
  ASSERT_EQ(faulty_->held.size(), 3u);
  faulty_->hold_status = false;
  for (auto& done : faulty_->held)
    done(fail(Errc::Timeout, "no reply"));
  faulty_->held.clear();
  run(3);
  EXPECT_GE(faulty_->status_queries - before, 6) << "polling resumes once the reply is in";
}

// A pushed change polls at once; one that comes while a poll is out (which may have read the
// state before the change) is read again as soon as that poll is answered, not a poll later.
TEST_F(ContractNet, APushedChangeIsPolledAtOnceAndAgainAfterAPollInFlight) {
  build();
  run(5);
  ASSERT_TRUE(faulty_->changed) << "the allocator registers for pushed changes";
  int before = faulty_->status_queries;
  faulty_->changed(1);
  ex_.run_for(seconds(0));
  EXPECT_EQ(faulty_->status_queries - before, 1) << "polled at once, in the same instant";
  faulty_->hold_status = true;
  run(1);  // every robot's next poll is now out, unanswered
  ASSERT_EQ(faulty_->held.size(), 3u);
  before = faulty_->status_queries;
  faulty_->changed(1);
  ex_.run_for(seconds(0));
  EXPECT_EQ(faulty_->status_queries, before) << "no second poll while one is out";
  faulty_->hold_status = false;
  auto held = std::move(faulty_->held);
  faulty_->held.clear();
  for (auto& done : held)
    done(fail(Errc::Timeout, "no reply"));
  ex_.run_for(seconds(0));
  EXPECT_EQ(faulty_->status_queries - before, 1) << "robot 1 asked again at once, only robot 1";
}

TEST_F(ContractNet, RestartsAtRandomMomentsNeverLoseOrDoubleATask) {
  build();
  uint64_t x = 11;
  auto next = [&] { return (x = x * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; };
  for (int i = 0; i < 12; ++i)
    submit(ZoneId(1 + next() % 4), int(1 + next() % 3));
  for (int round = 0; round < 15; ++round) {
    run_checked(int(next() % 90));
    crash_and_restart(int(next() % 30));
  }
  run_checked(20000);
  // Finished tasks are not restored (the store has them), so the ledger holds every outcome.
  EXPECT_EQ(ledger_.history.size(), 12u);
  for (const auto& [id, states] : ledger_.history) {
    EXPECT_EQ(states.back(), TaskState::Done) << "task " << id;
    EXPECT_EQ(ledger_.done[id], 1) << "task " << id;
  }
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
  EXPECT_EQ(orphan_seconds_, 0);
}

}  // namespace
}  // namespace roboclean::testing
