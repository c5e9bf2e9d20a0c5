#include "base/real_executor.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <future>
#include <memory>
#include <stdexcept>
#include <vector>

namespace roboclean {
namespace {

using std::chrono::milliseconds;

TEST(RealExecutor, RunsPostedWorkAndTimersInOrderOnItsThread) {
  std::promise<std::vector<int>> done;  // before the executor, whose timer may still set it
  RealExecutor ex;
  ex.start_thread();
  auto order = std::make_shared<std::vector<int>>();
  ex.schedule_after(milliseconds(30), [&, order] {
    order->push_back(3);
    done.set_value(*order);
  });
  ex.schedule_after(milliseconds(10), [order] { order->push_back(2); });
  ex.post([order, &ex] {
    EXPECT_TRUE(ex.in_loop_thread());
    order->push_back(1);
  });
  auto result = done.get_future();
  ASSERT_EQ(result.wait_for(std::chrono::seconds(5)), std::future_status::ready);
  EXPECT_EQ(result.get(), (std::vector<int>{1, 2, 3}));
  ex.stop();
}

TEST(RealExecutor, AJobThatThrowsIsCountedAndTheLoopGoesOn) {
  std::promise<void> after;  // before the executor, whose timer may still set it
  RealExecutor ex;
  ex.start_thread();
  ex.post([] { throw std::runtime_error("a bug in a handler"); });
  ex.schedule_after(milliseconds(5), [] { throw 42; });
  ex.schedule_after(milliseconds(20), [&] { after.set_value(); });
  auto done = after.get_future();
  ASSERT_EQ(done.wait_for(std::chrono::seconds(5)), std::future_status::ready);
  EXPECT_EQ(ex.failed_callbacks(), 2u);
  ex.stop();
}

TEST(RealExecutor, CancelledTimerNeverRuns) {
  RealExecutor ex;
  ex.start_thread();
  std::atomic<bool> ran{false};
  auto id = ex.schedule_after(milliseconds(20), [&] { ran = true; });
  ex.cancel(id);
  std::promise<void> later;
  ex.schedule_after(milliseconds(50), [&] { later.set_value(); });
  later.get_future().wait();
  EXPECT_FALSE(ran);
  ex.stop();
}

// The wall clock steps back an hour (NTP, an operator): monotonic timers keep their period, and
// a timer set for a wall time waits for the wall clock to get there again.
TEST(RealExecutor, AWallClockStepMovesWallTimersOnly) {
  // Declared before the executor, so that its thread never outlives what it touches.
  std::atomic<int64_t> offset_ms{0};
  std::promise<void> ticked_after_step;
  std::atomic<int> ticks{0};
  std::atomic<bool> wall_timer_ran{false};
  std::function<void()> tick;
  RealExecutor ex([&] { return RealExecutor::system_wall_clock()() + Duration{offset_ms.load()}; });
  tick = [&] {
    if (++ticks == 3) offset_ms = -3'600'000;  // during the third period
    if (ticks == 8) {
      ticked_after_step.set_value();
      return;
    }
    ex.schedule_after(milliseconds(50), tick);
  };
  ex.start_thread();
  ex.post([&] {
    ex.schedule_at(ex.now() + milliseconds(300), [&] { wall_timer_ran = true; });
    ex.schedule_after(milliseconds(50), tick);
  });
  auto f = ticked_after_step.get_future();
  ASSERT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready)
      << "the 50 ms heartbeat stalled after the step (" << ticks << " ticks)";
  // 8 ticks of 50 ms are over well before the wall clock is back at the wall timer's time.
  std::promise<void> waited;
  ex.schedule_after(milliseconds(400), [&] { waited.set_value(); });
  waited.get_future().wait();
  EXPECT_FALSE(wall_timer_ran) << "a wall timer ran an hour early";
  ex.stop();
}

TEST(RealExecutor, WallTimersRunWhenTheWallClockReachesThem) {
  std::promise<TimePoint> ran;  // before the executor, whose timer may still set it
  RealExecutor ex;
  ex.start_thread();
  TimePoint due = ex.now() + milliseconds(80);
  ex.post([&, due] { ex.schedule_at(due, [&] { ran.set_value(ex.now()); }); });
  auto f = ran.get_future();
  ASSERT_EQ(f.wait_for(std::chrono::seconds(5)), std::future_status::ready);
  EXPECT_GE(f.get(), due);
  ex.stop();
}

}  // namespace
}  // namespace roboclean
