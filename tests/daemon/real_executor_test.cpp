#include "daemon/real_executor.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <vector>

namespace roboclean {
namespace {

using std::chrono::milliseconds;

TEST(RealExecutor, RunsPostedWorkAndTimersInOrderOnItsThread) {
  RealExecutor ex;
  ex.start_thread();
  std::promise<std::vector<int>> done;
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

}  // namespace
}  // namespace roboclean
