// Recontracting by exchange: two tasks held by two robots swap when both robots' plans end
// sooner for it, as a whole or not at all; routine work waits for the awards to settle, at most
// settle_limit, and urgent work does not wait.
#include "tests/agents/contract_net_fixture.hpp"

namespace roboclean::testing {
namespace {

// Robots 1 and 3 (bases at the two ends of the floor; robot 2 is offline) get four tasks at
// once: the middle zone, then the left zone three times. In queue order, robot 3 wins two left
// tasks (plans of 266 and 290 steps). No task alone is cheaper on the other robot: robot 1
// taking a left task from robot 3 would end at 395. Swapping the middle task for one of robot
// 3's left ones ends both plans sooner (258 and 282).
class Exchange : public ContractNet {
 protected:
  void give_two_robots_four_tasks() {
    build("recontract");
    ASSERT_TRUE(world().set_online(2, false));
    run(2);
    middle_ = submit(2);
    for (TaskId& t : left_)
      t = submit(1);
  }
  const AuctionRecord* first_exchange() const {
    for (const AuctionRecord& a : ledger_.auctions) {
      if (a.exchanged_for) return &a;
    }
    return nullptr;
  }
  TaskId middle_ = 0;
  TaskId left_[3] = {};
};

TEST_F(Exchange, TwoTasksSwapWhenNoSingleMoveHelps) {
  give_two_robots_four_tasks();
  run(0);
  const AuctionRecord* swap = first_exchange();
  ASSERT_NE(swap, nullptr) << "no exchange in " << ledger_.auctions.size() << " auctions";
  EXPECT_EQ(swap->task, middle_);
  EXPECT_EQ(swap->held_by, 1);
  EXPECT_EQ(swap->winner, 3);
  EXPECT_EQ(swap->exchanged_for, left_[0]);
  ASSERT_EQ(swap->bids.size(), 2U);
  EXPECT_EQ(swap->bids[0].value, 258.0);  // robot 1 with two left tasks
  EXPECT_EQ(swap->bids[1].value, 282.0);  // robot 3 with the middle one and a left one
  // Before the swap, the move round had left nothing to move.
  for (const AuctionRecord& a : ledger_.auctions) {
    if (&a == swap) break;
    if (a.held_by) {
      EXPECT_EQ(a.winner, a.held_by) << "auction " << a.id;
    }
  }
  EXPECT_EQ(record(middle_).robot, 3);
  EXPECT_EQ(record(left_[0]).robot, 1);
  auto robots = allocator_->robots();
  EXPECT_EQ(robots[0].tasks, (std::vector<TaskId>{left_[0], left_[1]}));
  EXPECT_EQ(robots[2].tasks, (std::vector<TaskId>{middle_, left_[2]}));
  // Nothing started before the awards settled: each robot's first run is a task it kept.
  EXPECT_EQ(ledger_.holders[middle_], (std::set<RobotId>{1, 3}));
  run(3000);
  expect_all_done_once();
  EXPECT_EQ(record(middle_).robot, 3);
  EXPECT_EQ(record(left_[0]).robot, 1);
}

// The candidate is cancelled while the last price is on its way: the manager still picks the
// swap, but the allocator finds the candidate gone and moves nothing. (The cancellation is a
// change, so later rounds may swap the middle task for another left one.)
TEST_F(Exchange, ASwapWhoseCandidateChangedMeanwhileMovesNothing) {
  give_two_robots_four_tasks();
  bool cancelled = false;
  bus_.set_filter([&](const Message& m) {
    if (!cancelled && m.performative == Performative::ProposeExchange && m.sender == 3 &&
        m.task == middle_ && !m.exchange.empty()) {
      cancelled = true;
      EXPECT_TRUE(allocator_->cancel(left_[0]));
    }
    return false;
  });
  run(0);
  ASSERT_TRUE(cancelled);
  const AuctionRecord* priced = nullptr;
  for (const AuctionRecord& a : ledger_.auctions) {
    if (a.task == middle_ && a.held_by && a.bids.size() == 2 && !priced) priced = &a;
  }
  ASSERT_NE(priced, nullptr) << "the manager priced no swap";
  EXPECT_FALSE(priced->exchanged_for);
  EXPECT_EQ(priced->winner, 1);  // who holds it after: still robot 1
  for (const AuctionRecord& a : ledger_.auctions) {
    if (a.exchanged_for) {
      EXPECT_NE(*a.exchanged_for, left_[0]);
    }
  }
  EXPECT_EQ(record(left_[0]).task.state, TaskState::Cancelled);
  EXPECT_EQ(ledger_.holders[left_[0]], (std::set<RobotId>{3}));
  bus_.set_filter(nullptr);
  run(3000);
  for (TaskId t : {middle_, left_[1], left_[2]})
    EXPECT_EQ(ledger_.done[t], 1) << "task " << t;
  EXPECT_EQ(ledger_.done.count(left_[0]), 0U);
}

// Robot 2 never bids, so every auction lasts the 2 s bid timeout: four tasks take 8 s to award.
// The robot that wins routine work starts it at the 5 s settle limit, not before and not after
// the last award; urgent work starts as soon as it is won.
TEST_F(Exchange, RoutineWorkWaitsForTheAwardsAtMostTheSettleLimit) {
  build("recontract");
  bus_.set_filter(
      [](const Message& m) { return m.sender == 2 && m.performative == Performative::Propose; });
  TaskId urgent = submit(1, 0);
  for (ZoneId z : {2, 3, 4})
    submit(z);
  run(3);
  EXPECT_EQ(record(urgent).task.state, TaskState::Running) << "urgent work waited";
  EXPECT_EQ(faulty_->clean_commands, 1);
  run(1);  // 4 s: the first routine task is awarded, and waits
  EXPECT_EQ(ledger_.auctions.size(), 2U);
  EXPECT_EQ(faulty_->clean_commands, 1);
  run(1);  // 5 s: the limit, with two auctions still to come
  EXPECT_EQ(faulty_->clean_commands, 2);
  EXPECT_EQ(ledger_.auctions.size(), 2U);
  bus_.set_filter(nullptr);
  run(3000);
  expect_all_done_once();
}

TEST_F(Exchange, TheDeadlineStrategyNeitherExchangesNorWaits) {
  build("deadline");
  ASSERT_TRUE(world().set_online(2, false));
  run(2);
  submit(2);
  for (int i = 0; i < 3; ++i)
    submit(1);
  run(0);
  EXPECT_EQ(first_exchange(), nullptr);
  EXPECT_EQ(ledger_.auctions.size(), 4U);
  EXPECT_EQ(faulty_->clean_commands, 2);
  run(3000);
  expect_all_done_once();
}

// A task a second for two minutes, each due within a minute: every plan is late, and its cost,
// mostly lateness, changes at every arrival and every second. Swaps are made only for a real
// gain, not to and fro for a hair (2,681 swaps in 40,898 auctions without the margin).
TEST_F(Exchange, LateWorkDoesNotMakeTasksSwapToAndFro) {
  build("recontract");
  for (int i = 0; i < 120; ++i) {
    submit(ZoneId(1 + i % 4), 2, 60);
    run(1);
  }
  int exchanges = 0;
  for (const AuctionRecord& a : ledger_.auctions)
    exchanges += a.exchanged_for ? 1 : 0;
  EXPECT_LE(exchanges, 60) << "of " << ledger_.auctions.size() << " auctions";
  run(20000);
  expect_all_done_once();
}

}  // namespace
}  // namespace roboclean::testing
