#include "agents/bid_strategy.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace roboclean {
namespace {

struct Fixture {
  BatteryModel battery;
  Task task;
  std::vector<QueuedWork> queue;
  void queue_task(int32_t priority, int64_t out, int64_t clean, int64_t back) {
    QueuedWork q;
    q.task.priority = priority;
    q.out = out;
    q.clean = clean;
    q.back = back;
    queue.push_back(q);
  }
  BidContext context(int64_t move, int64_t clean, int64_t out) {
    BidContext c;
    c.task = &task;
    c.estimate = Estimate{move, clean, out};
    c.out = out;
    c.queue = &queue;
    c.battery = &battery;
    c.steps_to_deadline = 100000;
    return c;
  }
};

TEST(BidStrategy, PaperIsMoveAndCleanTimesAllocatedTasks) {
  Fixture f;
  auto paper = make_paper_strategy();
  EXPECT_EQ(paper->bid(f.context(14, 2560, 14)), 0.0);  // nothing allocated yet
  f.queue.resize(2);
  EXPECT_EQ(paper->bid(f.context(7, 2880, 7)), (7.0 + 2880.0) * 2);
  BidContext unavailable = f.context(7, 2880, 7);
  unavailable.available = false;
  EXPECT_FALSE(paper->bid(unavailable));
}

TEST(BidStrategy, FinishTimeCountsQueuedWorkAndReturns) {
  Fixture f;
  auto finish = make_finish_time_strategy();
  EXPECT_EQ(finish->bid(f.context(10, 100, 10)), 110.0);
  f.queue_task(1, 20, 200, 20);
  f.task.priority = 2;  // after the queued task: out 20 + clean 200 + back 20, then ours
  EXPECT_EQ(finish->bid(f.context(10, 100, 10)), 240.0 + 110.0);
  f.task.priority = 0;  // ahead of it
  EXPECT_EQ(finish->bid(f.context(10, 100, 10)), 110.0);
}

TEST(BidStrategy, FinishTimeWaitsForRecharge) {
  Fixture f;
  auto finish = make_finish_time_strategy();
  BidContext c = f.context(0, 3000, 0);
  c.charge = 20.0;  // 3000 cleaning steps need ~42 %
  double full = *finish->bid(f.context(0, 3000, 0));
  double low = *finish->bid(c);
  EXPECT_EQ(full, 3000.0);
  EXPECT_GT(low, full + 2000.0);  // hours of charging first
}

TEST(BidStrategy, DeadlinePenalisesLatenessItCauses) {
  Fixture f;
  auto deadline = make_deadline_strategy();
  auto finish = make_finish_time_strategy();
  BidContext c = f.context(10, 100, 10);
  c.steps_to_deadline = 50;  // cannot be met: 60 steps late
  EXPECT_EQ(finish->bid(c), 110.0);
  // The deadline bid is the end of all the robot's work (the new zone and the way home: 120)
  // plus four times the lateness.
  EXPECT_EQ(deadline->bid(c), 120.0 + 4.0 * 60);
  EXPECT_TRUE(make_strategy("deadline"));
  EXPECT_EQ(make_strategy("fastest").error().code, Errc::Invalid);
}

TEST(BidStrategy, RecontractBidsTheDeadlineBidAndAsksForReauctions) {
  Fixture f;
  auto recontract = make_recontract_strategy();
  f.queue_task(1, 20, 200, 20);
  f.task.priority = 2;  // after the queued task
  BidContext c = f.context(10, 100, 10);
  c.steps_to_deadline = 300;
  // The queued zone ends at 240 with the robot home; ours is clean at 240 + 10 + 100 = 350, 50
  // steps late, and the robot is home at 360: 360 + 4 x 50.
  EXPECT_EQ(recontract->bid(c), 360.0 + 4.0 * 50);
  EXPECT_EQ(recontract->bid(c), make_deadline_strategy()->bid(c));
  c.available = false;
  EXPECT_FALSE(recontract->bid(c));
  EXPECT_TRUE(recontract->recontracts());
  EXPECT_FALSE(make_deadline_strategy()->recontracts());
  EXPECT_FALSE(make_paper_strategy()->recontracts());
  EXPECT_EQ((*make_strategy("recontract"))->name(), "recontract");
}

// Exchanges compare two robots' whole plans: the lateness a plan has whatever the new task does
// counts too, where a bid counts only what the task adds.
TEST(BidStrategy, PlanCostCountsTheLatenessOfTheWholePlan) {
  Fixture f;
  auto recontract = make_recontract_strategy();
  f.queue_task(1, 20, 200, 20);  // clean at 220 against a deadline of 100: 120 late on its own
  BidContext c = f.context(10, 100, 10);
  c.steps_to_deadline = 100;
  f.task.priority = 2;  // after it: clean at 350, 250 late; the robot is home at 360
  EXPECT_EQ(recontract->bid(c), 360.0 + 4.0 * 250);
  EXPECT_EQ(recontract->plan_cost(c), 360.0 + 4.0 * (250 + 120));
  f.task.priority = 0;  // ahead of it: clean at 110 (10 late), and it at 340 (240 late)
  EXPECT_EQ(recontract->bid(c), 360.0 + 4.0 * (10 + 240 - 120));
  EXPECT_EQ(recontract->plan_cost(c), 360.0 + 4.0 * (10 + 240));
  c.available = false;
  EXPECT_FALSE(recontract->plan_cost(c));
  f.queue.clear();
  c.available = true;
  EXPECT_EQ(make_paper_strategy()->plan_cost(c), make_paper_strategy()->bid(c));
}

}  // namespace
}  // namespace roboclean

namespace roboclean {
namespace {

// A sweep of 14,400 steps drains 200 %: two legs and one full charge between them (at the
// default Botvac rates, 85 % usable a charge).
TEST(BidStrategy, AZoneBiggerThanOneChargeCountsTheChargesBetweenLegs) {
  Fixture f;
  auto finish = make_finish_time_strategy();
  const BatteryModel& b = f.battery;
  const int64_t out = 100, clean = 14'400, back = 100;
  double bid = *finish->bid(f.context(out, clean, out));
  double travel = b.drain_per_travel_step * double(out + back);
  double per_leg = 100.0 - b.reserve - travel;
  double sweeping = b.drain_per_clean_step * double(clean);
  int64_t extra_legs = int64_t(std::ceil((sweeping - per_leg) / per_leg));
  EXPECT_EQ(extra_legs, 2);
  int64_t charge = int64_t((100.0 - b.reserve) / b.charge_per_step);
  EXPECT_EQ(bid, double(out + clean + extra_legs * (out + back + charge)));
  // A zone that fits in one charge has no such cost.
  EXPECT_EQ(*finish->bid(f.context(out, 3000, out)), double(out + 3000));
  // The paper's bid counts them in CleanTime.
  f.queue_task(1, 10, 10, 10);
  EXPECT_EQ(*make_paper_strategy()->bid(f.context(out, clean, out)),
            double(out + clean + extra_legs * (out + back + charge)));
}

}  // namespace
}  // namespace roboclean
