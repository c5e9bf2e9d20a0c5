// The production executor: one thread runs posted callbacks and timers in time order.
#pragma once

#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "agents/executor.hpp"

namespace roboclean {

class RealExecutor final : public Executor {
 public:
  RealExecutor() = default;
  ~RealExecutor() override;
  RealExecutor(const RealExecutor&) = delete;
  RealExecutor& operator=(const RealExecutor&) = delete;

  TimePoint now() const override;
  TimerId schedule_at(TimePoint when, Callback fn) override;
  void cancel(TimerId id) override;
  void post(Callback fn) override;

  // Runs the loop on the calling thread until stop(); or on a thread of its own.
  void run();
  void start_thread();
  // Makes run() return after the callback now running; joins the own thread if there is one.
  void stop();
  bool in_loop_thread() const { return std::this_thread::get_id() == loop_thread_; }

 private:
  using Key = std::pair<TimePoint, TimerId>;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Callback> posted_;
  std::map<Key, Callback> timers_;
  std::unordered_map<TimerId, TimePoint> timer_times_;
  TimerId next_id_ = 1;
  bool stopping_ = false;
  std::thread own_thread_;
  std::thread::id loop_thread_;
};

}  // namespace roboclean
