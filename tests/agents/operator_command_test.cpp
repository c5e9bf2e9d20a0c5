// What an operator tells one robot (FleetControl::command_robot) and changes to a task that has
// not started (update_task), on the simulator in virtual time: the one-robot-per-task checker
// runs throughout.
#include <gmock/gmock.h>

#include "tests/agents/contract_net_fixture.hpp"

namespace roboclean::testing {
namespace {

class OperatorCommands : public ContractNet {
 protected:
  Result<void> command(RobotId robot, RobotCommand c) {
    std::optional<Result<void>> outcome;
    allocator_->command_robot(robot, c, "test operator", [&](Result<void> r) { outcome = r; });
    run(1);
    EXPECT_TRUE(outcome.has_value()) << "no answer to " << to_string(c);
    return outcome.value_or(fail(Errc::Timeout, "no answer"));
  }
  RobotView view(RobotId robot) {
    for (const auto& v : allocator_->robots())
      if (v.id == robot) return v;
    ADD_FAILURE() << "no robot " << robot;
    return {};
  }
  // Runs until the task runs; returns its robot.
  RobotId until_running(TaskId t) {
    for (int i = 0; i < 200 && record(t).task.state != TaskState::Running; ++i)
      run_checked(1);
    EXPECT_EQ(record(t).task.state, TaskState::Running);
    return record(t).robot.value_or(0);
  }
};

TEST_F(OperatorCommands, PauseAndResumeKeepTheRunOnItsRobot) {
  build();
  TaskId t = submit(3);
  RobotId r = until_running(t);
  ASSERT_TRUE(command(r, RobotCommand::Pause));
  run_checked(30);
  EXPECT_EQ(view(r).status->state, RobotState::Paused);
  EXPECT_EQ(record(t).task.state, TaskState::Running) << "a paused run stays its robot's";
  EXPECT_FALSE(command(r, RobotCommand::Pause)) << "pausing twice is refused";
  ASSERT_TRUE(command(r, RobotCommand::Resume));
  run_checked(2000);
  expect_all_done_once();
  EXPECT_EQ(record(t).robot, r);
  EXPECT_EQ(record(t).auctions, 1);
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
}

TEST_F(OperatorCommands, OutOfServiceHandsItsTasksToAnotherRobotUntilReturned) {
  build();
  TaskId t = submit(3);
  TaskId queued = submit(3);
  RobotId r = until_running(t);
  ASSERT_TRUE(command(r, RobotCommand::OutOfService));
  EXPECT_FALSE(view(r).in_service);
  EXPECT_TRUE(view(r).tasks.empty());
  run_checked(3000);
  expect_all_done_once();
  EXPECT_NE(record(t).robot, r) << "another robot finished the task";
  EXPECT_NE(record(queued).robot, r);
  EXPECT_EQ(world().phase(r), sim::SimWorld::Phase::Docked) << "sent home";
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
  // Back in service, it bids again (it is the only robot left to take the next task).
  for (RobotId other = 1; other <= 3; ++other) {
    if (other == r) continue;
    Result<void> out = command(other, RobotCommand::OutOfService);
    ASSERT_TRUE(out) << out.error().message;
  }
  ASSERT_TRUE(command(r, RobotCommand::ReturnToService));
  EXPECT_TRUE(view(r).in_service);
  TaskId next = submit(1);
  run_checked(3000);
  EXPECT_EQ(record(next).task.state, TaskState::Done);
  EXPECT_EQ(record(next).robot, r);
}

TEST_F(OperatorCommands, OutOfServiceKeptFromBeforeARestartHoldsFromTheRobotsDiscovery) {
  build();
  allocator_->keep_out_of_service(1, "maintenance (kept)");  // a known robot: at once
  EXPECT_FALSE(view(1).in_service);
  ASSERT_TRUE(command(1, RobotCommand::ReturnToService));
  RobotId r = until_running(submit(3));
  ASSERT_TRUE(command(r, RobotCommand::OutOfService));
  // The store's mark is given before the robots are discovered again.
  crash_and_restart(0, [&] { allocator_->keep_out_of_service(r, "maintenance (kept)"); });
  EXPECT_FALSE(view(r).in_service);
  TaskId t = submit(3);
  TaskId u = submit(1);
  run_checked(3000);
  expect_all_done_once();
  EXPECT_NE(record(t).robot, r);
  EXPECT_NE(record(u).robot, r);
  EXPECT_FALSE(view(r).in_service);
  ASSERT_TRUE(command(r, RobotCommand::ReturnToService));
  EXPECT_TRUE(view(r).in_service);
}

TEST_F(OperatorCommands, StopEndsTheRunAndHoldsTheRobotUntilItIsSentHome) {
  build();
  TaskId t = submit(3);
  RobotId r = until_running(t);
  ASSERT_TRUE(command(r, RobotCommand::Stop));
  EXPECT_TRUE(view(r).held);
  run_checked(20);
  EXPECT_EQ(world().phase(r), sim::SimWorld::Phase::Stopped);
  EXPECT_NE(record(t).robot, r) << "the task went to another robot";
  ASSERT_TRUE(command(r, RobotCommand::SendToBase));
  run_checked(3000);
  EXPECT_FALSE(view(r).held) << "docked: it takes work again";
  expect_all_done_once();
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
}

TEST_F(OperatorCommands, AnEmptiedBinPutsTheRobotBackToWork) {
  build();
  ASSERT_TRUE(world().fill_bin(2));
  run(3);
  EXPECT_EQ(view(2).status->state, RobotState::Error);
  ASSERT_TRUE(command(2, RobotCommand::BinEmptied));
  run(3);
  EXPECT_EQ(view(2).status->state, RobotState::Idle);
  EXPECT_TRUE(command(2, RobotCommand::FindMe));
  EXPECT_TRUE(world().beeping(2));
  EXPECT_EQ(command(9, RobotCommand::Pause).error().code, Errc::NotFound);
}

TEST_F(OperatorCommands, ALastErrorIsKeptWithItsTimeAndClearedWhenThePollsWorkAgain) {
  build();
  EXPECT_TRUE(view(2).online);
  ASSERT_TRUE(world().set_online(2, false));
  run(2);
  RobotView v = view(2);
  EXPECT_FALSE(v.online) << "the simulator says offline for sure";
  EXPECT_THAT(v.last_error, ::testing::HasSubstr("offline"));
  EXPECT_EQ(v.last_error_source, ErrorSource::Poll);
  ASSERT_TRUE(v.last_error_at.has_value());
  EXPECT_LE(*v.last_error_at, ex_.now());
  ASSERT_TRUE(world().set_online(2, true));
  run(3);
  EXPECT_TRUE(view(2).online);
  EXPECT_EQ(view(2).last_error, "");
  EXPECT_FALSE(view(2).last_error_at.has_value());
}

TEST_F(OperatorCommands, AChangedTaskIsAuctionedAgainButARunningOneCannotBeChanged) {
  build();
  TaskId running = submit(3);
  (void)submit(1);
  (void)submit(2);
  TaskId waiting = submit(4, 5);  // every robot is busy: it waits, allocated or queued
  until_running(running);
  ASSERT_NE(record(waiting).task.state, TaskState::Running);
  int auctions_before = record(waiting).auctions;
  auto changed = allocator_->update_task(waiting, 0, ex_.now() + seconds(600));
  ASSERT_TRUE(changed) << changed.error().message;
  EXPECT_EQ(changed->task.priority, 0);
  run_checked(10);
  EXPECT_GT(record(waiting).auctions, auctions_before);
  auto refused = allocator_->update_task(running, 0, std::nullopt);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, Errc::Rejected);
  run_checked(3000);
  expect_all_done_once();
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
}

}  // namespace
}  // namespace roboclean::testing
