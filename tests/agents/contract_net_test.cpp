// The contract net end to end on the simulator, in virtual time: awards, refusals, timeouts,
// robots dropping out at every stage, cancellation. The invariant checked throughout: every task
// ends done exactly once and none is lost.
#include "tests/agents/contract_net_fixture.hpp"

namespace roboclean::testing {
namespace {

using std::chrono::seconds;

TEST_F(ContractNet, PaperBidsSpreadTasksAndTiesGoToTheLowestId) {
  build();
  TaskId a = submit(1);
  TaskId b = submit(2);
  TaskId c = submit(3);
  run(0);
  ASSERT_EQ(ledger_.auctions.size(), 3U);
  // Every idle robot bids 0 on the first task: robot 1 wins the tie.
  for (const Bid& bid : ledger_.auctions[0].bids)
    EXPECT_EQ(bid.value, 0.0);
  EXPECT_EQ(ledger_.auctions[0].winner, 1);
  EXPECT_EQ(ledger_.auctions[1].winner, 2);
  EXPECT_EQ(ledger_.auctions[2].winner, 3);
  // Robot 1's second bid is (MoveTime + CleanTime) x 1: base (0,0) -> (4,2) is 6, zone 2 is 120.
  EXPECT_EQ(ledger_.auctions[1].bids[0].value, 6.0 + 120.0);
  run(2000);
  expect_all_done_once();
  EXPECT_EQ(record(a).robot, 1);
  EXPECT_EQ(record(b).robot, 2);
  EXPECT_EQ(record(c).robot, 3);
}

TEST_F(ContractNet, TasksRunOneAfterAnotherInAllocationOrder) {
  build();
  ASSERT_TRUE(world().set_online(2, false));
  ASSERT_TRUE(world().set_online(3, false));
  run(2);
  TaskId late = submit(1, 2);
  TaskId urgent = submit(3, 1);
  run(0);
  EXPECT_EQ(record(urgent).robot, 1);
  EXPECT_EQ(record(late).robot, 1);
  run(3000);
  expect_all_done_once();
  EXPECT_LT(*record(urgent).finished, *record(late).started);
}

TEST_F(ContractNet, SilentBidderCountsAsRefusalAfterTheTimeout) {
  build();
  bus_.set_filter(
      [](const Message& m) { return m.sender == 2 && m.performative == Performative::Propose; });
  TimePoint before = ex_.now();
  TaskId t = submit(2);
  run(5);
  ASSERT_EQ(ledger_.auctions.size(), 1U);
  EXPECT_EQ(ledger_.auctions[0].closed - before, seconds(2));  // the bid timeout
  EXPECT_FALSE(ledger_.auctions[0].bids[1].value);             // robot 2: no bid
  EXPECT_EQ(record(t).robot, 1);
}

// Polls, bid timeouts and runs are timed on the monotonic clock: a step of the wall clock an hour
// back (NTP, an operator) must not stall them for an hour.
TEST_F(ContractNet, PollingAndAuctionsCarryOnWhenTheWallClockStepsBackAnHour) {
  build();
  TaskId first = submit(1);
  run(20);
  ASSERT_EQ(record(first).task.state, TaskState::Running);
  ex_.step_wall(-std::chrono::hours(1));
  // Polling: the agents notice a robot going away and the running task finish.
  ASSERT_TRUE(world().set_online(3, false));
  run(10);
  auto robots = allocator_->robots();
  auto three = std::find_if(robots.begin(), robots.end(), [](auto& r) { return r.id == 3; });
  ASSERT_NE(three, robots.end());
  EXPECT_EQ(three->agent, AgentState::Unallocated) << "robot 3's agent never polled again";
  // Auctions: a silent bidder's timeout still closes the auction after the bid timeout.
  bus_.set_filter(
      [](const Message& m) { return m.sender == 2 && m.performative == Performative::Propose; });
  TimePoint before = ex_.now();
  TaskId second = submit(3);
  run(5);
  ASSERT_EQ(ledger_.auctions.size(), 2U);
  EXPECT_EQ(ledger_.auctions[1].closed - before, seconds(2));
  EXPECT_TRUE(record(second).robot);
  bus_.set_filter(nullptr);
  run(2000);
  expect_all_done_once();
}

TEST_F(ContractNet, AFinishedTaskCanLeaveMemoryAnOpenOneCannot) {
  build();
  TaskId a = submit(1);
  TaskId b = submit(2);
  run(2000);
  TaskId c = submit(3);
  ASSERT_EQ(record(a).task.state,
            TaskState::Done);  // the last task looked up: forgetting clears it
  allocator_->forget(a);
  allocator_->forget(c);  // still open: stays
  EXPECT_FALSE(allocator_->task(a));
  EXPECT_TRUE(allocator_->task(b));
  EXPECT_TRUE(allocator_->task(c));
  run(2000);
  EXPECT_EQ(record(c).task.state, TaskState::Done);
}

// What a status poll reads: counted in place, and the same as counting the copies.
TEST_F(ContractNet, CountsAgreeWithTheRobotsAndTasksTheyCount) {
  build();
  auto expect_counts_match = [&] {
    FleetCounts c = allocator_->counts();
    std::map<TaskState, int64_t> open;
    for (const TaskRecord& t : allocator_->tasks()) {
      if (!is_final(t.task.state)) ++open[t.task.state];
    }
    size_t online = 0;
    for (const RobotView& r : allocator_->robots())
      online += r.online ? 1 : 0;
    EXPECT_EQ(c.robots, allocator_->robots().size());
    EXPECT_EQ(c.online, online);
    EXPECT_EQ(c.open_tasks, open);
    return c;
  };
  for (int zone = 1; zone <= 3; ++zone)
    submit(zone);
  EXPECT_EQ(expect_counts_match().open_tasks.at(TaskState::Queued), 3);
  run(3);
  ASSERT_TRUE(world().set_online(2, false));
  run(20);
  FleetCounts c = expect_counts_match();
  EXPECT_EQ(c.robots, 3U);
  EXPECT_EQ(c.online, 2U);
  EXPECT_FALSE(c.open_tasks.empty());
  ASSERT_TRUE(world().set_online(2, true));
  run(4000);
  EXPECT_TRUE(expect_counts_match().open_tasks.empty());
}

TEST_F(ContractNet, NobodyAvailableKeepsTheTaskQueuedUntilARobotReturns) {
  build();
  for (RobotId r = 1; r <= 3; ++r)
    ASSERT_TRUE(world().set_online(r, false));
  run(2);
  TaskId t = submit(1);
  run(600);
  EXPECT_EQ(record(t).task.state, TaskState::Queued);
  // Parked: announced again once a minute (parked_retry), not on every poll.
  EXPECT_GE(ledger_.auctions.size(), 2U);
  EXPECT_LE(ledger_.auctions.size(), 11U);
  ASSERT_TRUE(world().set_online(3, true));
  run(2);
  EXPECT_EQ(record(t).robot, 3);
  run(2000);
  expect_all_done_once();
}

// A robot's link drops at each stage of a clean. A lost link does not stop a robot, so its task
// stays with it (no second robot is sent) until it is heard from again. Back after 400 s, it has
// finished the run and says so: the task is done once, by that robot, without a new auction.
class DropOut : public ContractNet, public ::testing::WithParamInterface<int> {};

TEST_P(DropOut, TheTaskStaysWithItsRobotWhileItIsOutOfReach) {
  build();
  TaskId t = submit(3);  // robot 1 wins the first tie
  run(GetParam());
  ASSERT_EQ(record(t).robot, 1);
  ASSERT_TRUE(world().set_online(1, false));
  run_checked(400);
  EXPECT_EQ(record(t).robot, 1);
  EXPECT_TRUE(allocator_->robots()[0].checking);
  EXPECT_EQ(world().stats(2).travel_cells + world().stats(3).travel_cells, 0)
      << "no second robot was sent";
  EXPECT_EQ(world().stats(1).runs_completed, 1) << "robot 1 went on without its link";
  ASSERT_TRUE(world().set_online(1, true));
  run_checked(2000);
  expect_all_done_once();
  EXPECT_EQ(record(t).robot, 1);
  EXPECT_EQ(record(t).auctions, 1);
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
  EXPECT_EQ(orphan_seconds_, 0);
}

TEST_F(ContractNet, ARobotBackMidRunKeepsItsTask) {
  build();
  TaskId t = submit(3);
  run(40);
  ASSERT_TRUE(world().set_online(1, false));
  run_checked(20);
  ASSERT_TRUE(world().set_online(1, true));
  run_checked(2000);
  expect_all_done_once();
  EXPECT_EQ(record(t).robot, 1);
  EXPECT_EQ(record(t).auctions, 1);
  EXPECT_EQ(world().stats(1).runs_completed, 1);
  EXPECT_EQ(double_cleans_, 0) << first_double_clean_;
  EXPECT_EQ(orphan_seconds_, 0);
}

// 0: the award and the start command on their way; 3: travelling; 40: cleaning.
INSTANTIATE_TEST_SUITE_P(Stages, DropOut, ::testing::Values(0, 3, 40));

TEST_F(ContractNet, DropOutDuringAnAuctionCountsAsRefusal) {
  build();
  // Robot 1 goes offline after the call for proposals, before its reply reaches the manager.
  bus_.set_filter([this](const Message& m) {
    if (m.performative == Performative::Cfp) (void)world().set_online(1, false);
    return m.sender == 1 && m.performative == Performative::Propose;
  });
  TaskId t = submit(1);
  run(3);
  bus_.set_filter(nullptr);
  EXPECT_NE(record(t).robot, 1);
  ASSERT_TRUE(world().set_online(1, true));
  run(2000);
  expect_all_done_once();
}

TEST_F(ContractNet, BinFullMidCleanHandsTheTaskToAnotherRobot) {
  build();
  TaskId t = submit(3);
  run(40);
  ASSERT_EQ(record(t).task.state, TaskState::Running);
  ASSERT_TRUE(world().fill_bin(1));
  run(3000);
  expect_all_done_once();
  EXPECT_NE(record(t).robot, 1);
  auto views = allocator_->robots();
  EXPECT_EQ(views[0].status->error, kErrorBinFull);
}

TEST_F(ContractNet, CancelWithdrawsQueuedAllocatedAndRunningTasks) {
  build();
  for (RobotId r = 2; r <= 3; ++r)
    ASSERT_TRUE(world().set_online(r, false));
  run(2);
  TaskId running = submit(1);
  TaskId waiting = submit(2);
  run(20);
  ASSERT_EQ(record(running).task.state, TaskState::Running);
  ASSERT_EQ(record(waiting).task.state, TaskState::Allocated);
  ASSERT_TRUE(allocator_->cancel(running));
  ASSERT_TRUE(allocator_->cancel(waiting));
  EXPECT_FALSE(allocator_->cancel(waiting));  // already cancelled
  run(5);
  EXPECT_EQ(world().stats(1).runs_aborted, 1);  // stopped and sent home
  run(500);
  EXPECT_EQ(world().phase(1), sim::SimWorld::Phase::Docked);
  EXPECT_EQ(record(running).task.state, TaskState::Cancelled);
  EXPECT_EQ(record(waiting).task.state, TaskState::Cancelled);
  EXPECT_EQ(ledger_.done.count(running), 0U);
  EXPECT_TRUE(allocator_->robots()[0].tasks.empty());
}

TEST_F(ContractNet, UnknownZoneAndZonesInUseAreRefused) {
  build();
  TaskRequest r;
  r.zone = 99;
  EXPECT_EQ(allocator_->submit(r).error().code, Errc::NotFound);
  TaskId t = submit(1);
  EXPECT_EQ(allocator_->remove_zone(1).error().code, Errc::Rejected);
  EXPECT_FALSE(allocator_->add_zone({9, "outside", {}, Rect{10, 0, 20, 3}}));
  EXPECT_TRUE(allocator_->add_zone({9, "corner", {}, Rect{10, 0, 12, 2}}));
  run(2000);
  EXPECT_EQ(record(t).task.state, TaskState::Done);
  EXPECT_TRUE(allocator_->remove_zone(1));
  r.zone = 1;  // the zone the robots asked for last: a kept answer must not outlive it
  EXPECT_EQ(allocator_->submit(r).error().code, Errc::NotFound);
}

// Robot 1, alone, is given three tasks (it starts the first); then robot 3 comes online.
class Recontract : public ContractNet {
 protected:
  void give_robot_one_three_tasks(const std::string& strategy) {
    build(strategy);
    for (RobotId r = 2; r <= 3; ++r)
      ASSERT_TRUE(world().set_online(r, false));
    run(2);
    first_ = submit(1);
    right_ = submit(3);
    middle_ = submit(2);
    run(5);
    ASSERT_EQ(record(first_).task.state, TaskState::Running);
    ASSERT_EQ(record(right_).robot, 1);
    ASSERT_EQ(record(middle_).robot, 1);
    auctions_before_ = ledger_.auctions.size();
    ASSERT_TRUE(world().set_online(3, true));
    run(3);
  }
  TaskId first_ = 0, right_ = 0, middle_ = 0;
  size_t auctions_before_ = 0;
};

TEST_F(Recontract, AnUnstartedTaskMovesToARobotThatComesOnline) {
  give_robot_one_three_tasks("recontract");
  EXPECT_EQ(record(first_).robot, 1);  // running: never moved
  EXPECT_EQ(record(right_).robot, 3);  // the zone beside robot 3's base
  ASSERT_GT(ledger_.auctions.size(), auctions_before_);
  const AuctionRecord& again = ledger_.auctions[auctions_before_];
  EXPECT_EQ(again.task, right_);
  EXPECT_EQ(again.held_by, 1);
  EXPECT_EQ(again.winner, 3);
  EXPECT_FALSE(ledger_.auctions[0].held_by);  // the first award is no re-auction
  ASSERT_TRUE(again.bids[0].value && again.bids[2].value);
  EXPECT_LT(*again.bids[2].value, *again.bids[0].value);
  auto robots = allocator_->robots();
  EXPECT_EQ(std::count(robots[0].tasks.begin(), robots[0].tasks.end(), right_), 0);
  EXPECT_EQ(std::count(robots[2].tasks.begin(), robots[2].tasks.end(), right_), 1);
  run(3000);
  expect_all_done_once();
  EXPECT_EQ(record(right_).robot, 3);
}

TEST_F(Recontract, TheDeadlineStrategyNeverReauctions) {
  give_robot_one_three_tasks("deadline");
  EXPECT_EQ(ledger_.auctions.size(), auctions_before_);
  EXPECT_EQ(record(right_).robot, 1);
  run(3000);
  expect_all_done_once();
}

// The holder prices a re-auctioned task as if it did not hold it: with robot 1 alone, its bid
// equals the bid it made when the task was first announced.
TEST_F(Recontract, TheHolderBidsAsIfItDidNotHoldTheTask) {
  build("recontract");
  for (RobotId r = 2; r <= 3; ++r)
    ASSERT_TRUE(world().set_online(r, false));
  run(2);
  TaskId running = submit(1);
  run(5);
  ASSERT_EQ(record(running).task.state, TaskState::Running);
  TaskId queued = submit(3);
  run(0);
  // Its award, then (the queue being empty) its re-auction.
  std::vector<const AuctionRecord*> rounds;
  for (const AuctionRecord& a : ledger_.auctions) {
    if (a.task == queued) rounds.push_back(&a);
  }
  ASSERT_EQ(rounds.size(), 2U);
  ASSERT_TRUE(rounds[0]->bids[0].value);
  EXPECT_GT(*rounds[0]->bids[0].value, 0.0);
  EXPECT_EQ(rounds[1]->bids[0].value, rounds[0]->bids[0].value);
  EXPECT_FALSE(rounds[1]->bids[2].value);  // robot 3 is offline
  EXPECT_EQ(rounds[1]->winner, 1);
  EXPECT_EQ(record(queued).robot, 1);
  run(3000);
  expect_all_done_once();
}

TEST_F(ContractNet, RecontractKeepsEveryTaskDoneOnceUnderRandomDropOuts) {
  build("recontract");
  run_with_random_drop_outs(7, 0, 60, true);
  expect_all_done_once();
  EXPECT_GT(ledger_.auctions.size(), allocator_->tasks().size());  // re-auctions happened
}

TEST_F(ContractNet, ManyTasksWithRandomDropOutsAreAllDoneOnce) {
  build("deadline");
  run_with_random_drop_outs(42, 10, 200, false);
  expect_all_done_once();
}

}  // namespace
}  // namespace roboclean::testing
