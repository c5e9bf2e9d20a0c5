// Counts a backend's calls whose answers are still due, so that RobotBackend::stop() can finish
// when the last one arrives rather than poll for it. Executor thread only.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <utility>

#include "base/executor.hpp"

namespace roboclean {

class InFlight {
 public:
  explicit InFlight(Executor& executor) : executor_(executor) {}
  ~InFlight() { *alive_ = false; }
  InFlight(const InFlight&) = delete;
  InFlight& operator=(const InFlight&) = delete;

  // Wraps a completion callback: the call counts as in flight until it runs.
  template <class Callback>
  Callback track(Callback done) {
    ++count_;
    return [this, alive = alive_, done = std::move(done)](auto&&... args) mutable {
      if (!*alive) return;
      done(std::forward<decltype(args)>(args)...);
      if (--count_ == 0) finish();
    };
  }

  // Calls `stopped` once nothing is in flight (at once if nothing is), or after `grace`.
  void drain(Duration grace, std::function<void()> stopped) {
    stopped_ = std::move(stopped);
    if (count_ == 0) {
      finish();
      return;
    }
    grace_timer_ = executor_.schedule_after(grace, [this, alive = alive_] {
      if (*alive) finish();
    });
  }

  size_t count() const { return count_; }

 private:
  void finish() {
    if (!stopped_) return;
    executor_.cancel(grace_timer_);
    auto stopped = std::move(stopped_);
    stopped_ = nullptr;
    stopped();
  }

  Executor& executor_;
  size_t count_ = 0;
  std::function<void()> stopped_;
  Executor::TimerId grace_timer_ = 0;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace roboclean
