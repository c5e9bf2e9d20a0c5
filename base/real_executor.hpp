// The production executor: one thread runs posted callbacks and timers in time order. Timers set
// with schedule_after run on the monotonic clock; those set with schedule_at on the wall clock,
// which the loop re-reads at least once a second so that a step of it is noticed.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "base/executor.hpp"

namespace roboclean {

class RealExecutor final : public Executor {
 public:
  using WallClock = std::function<TimePoint()>;

  // `wall` is the wall clock (tests step it); the monotonic clock is always the system's.
  explicit RealExecutor(WallClock wall = system_wall_clock());
  ~RealExecutor() override;
  RealExecutor(const RealExecutor&) = delete;
  RealExecutor& operator=(const RealExecutor&) = delete;

  TimePoint now() const override { return wall_(); }
  SteadyTime steady_now() const override;
  TimerId schedule_after(Duration delay, Callback fn) override;
  TimerId schedule_at(TimePoint when, Callback fn) override;
  void cancel(TimerId id) override;
  void post(Callback fn) override;

  // Runs the loop on the calling thread until stop(); or on a thread of its own.
  void run();
  void start_thread();
  // Makes run() return after the callback now running; joins the own thread if there is one.
  void stop();
  bool in_loop_thread() const { return std::this_thread::get_id() == loop_thread_; }
  // Callbacks that threw: each was logged and the loop went on (a bug, never a normal path).
  uint64_t failed_callbacks() const { return failed_callbacks_.load(); }

  static WallClock system_wall_clock();

 private:
  // The next callback due, or none; then `wake` is when the loop must look again.
  Callback take_due(std::chrono::steady_clock::time_point& wake);

  WallClock wall_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Callback> posted_;
  std::map<std::pair<SteadyTime, TimerId>, Callback> steady_timers_;
  std::map<std::pair<TimePoint, TimerId>, Callback> wall_timers_;
  std::unordered_map<TimerId, SteadyTime> steady_due_;
  std::unordered_map<TimerId, TimePoint> wall_due_;
  TimerId next_id_ = 1;
  bool stopping_ = false;
  std::atomic<uint64_t> failed_callbacks_{0};
  std::thread own_thread_;
  std::thread::id loop_thread_;
};

}  // namespace roboclean
