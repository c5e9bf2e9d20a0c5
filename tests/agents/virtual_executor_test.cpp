#include "agents/virtual_executor.hpp"

#include <vector>

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace roboclean
