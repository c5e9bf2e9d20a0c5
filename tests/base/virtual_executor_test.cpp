#include "base/virtual_executor.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace roboclean {
namespace {

using std::chrono::seconds;

TEST(VirtualExecutor, RunsTimersInTimeThenSubmissionOrder) {
  VirtualExecutor ex;
  std::vector<int> order;
  ex.schedule_after(seconds(2), [&] { order.push_back(3); });
  ex.schedule_after(seconds(1), [&] { order.push_back(1); });
  ex.schedule_after(seconds(1), [&] { order.push_back(2); });
  ex.post([&] { order.push_back(0); });
  EXPECT_EQ(ex.run_until(TimePoint{} + seconds(5)), 4U);
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(ex.now(), TimePoint{} + seconds(5));
}

TEST(VirtualExecutor, CancelledTimersDoNotRun) {
  VirtualExecutor ex;
  bool ran = false;
  auto id = ex.schedule_after(seconds(1), [&] { ran = true; });
  EXPECT_FALSE(ex.idle());
  ex.cancel(id);
  EXPECT_TRUE(ex.idle());
  ex.run_for(seconds(2));
  EXPECT_FALSE(ran);
}

TEST(VirtualExecutor, TimeStopsAtTheTimerThatRuns) {
  VirtualExecutor ex(TimePoint{} + seconds(10));
  TimePoint seen{};
  ex.schedule_after(seconds(3), [&] { seen = ex.now(); });
  ASSERT_TRUE(ex.run_one());
  EXPECT_EQ(seen, TimePoint{} + seconds(13));
  EXPECT_FALSE(ex.run_one());
}

TEST(VirtualExecutor, TimersScheduledFromCallbacksRunInTheSameRun) {
  VirtualExecutor ex;
  int ticks = 0;
  std::function<void()> tick = [&] {
    if (++ticks < 5) ex.schedule_after(seconds(1), tick);
  };
  ex.schedule_after(seconds(1), tick);
  ex.run_for(seconds(3));
  EXPECT_EQ(ticks, 3);
  ex.run_for(seconds(10));
  EXPECT_EQ(ticks, 5);
}

TEST(VirtualExecutor, AWallClockStepMovesWallTimersOnly) {
  VirtualExecutor ex(TimePoint{} + std::chrono::hours(10));
  std::vector<std::string> ran;
  ex.schedule_after(seconds(60), [&] { ran.push_back("after 60 s"); });
  ex.schedule_at(ex.now() + seconds(120), [&] { ran.push_back("at 10:02"); });
  ex.run_for(seconds(30));
  ex.step_wall(-std::chrono::hours(1));
  EXPECT_EQ(ex.now(), TimePoint{} + std::chrono::hours(9) + seconds(30));
  ex.run_for(seconds(60));
  EXPECT_EQ(ran, (std::vector<std::string>{"after 60 s"}));
  ex.run_for(std::chrono::hours(1));  // wall 10:01:30
  EXPECT_EQ(ran.size(), 1U);
  ex.run_for(seconds(60));  // wall 10:02:30
  EXPECT_EQ(ran, (std::vector<std::string>{"after 60 s", "at 10:02"}));
  EXPECT_EQ(ex.steady_now(), SteadyTime{std::chrono::hours(1) + seconds(150)});
}

}  // namespace
}  // namespace roboclean
