// Timers and a loop, injected everywhere so that the core runs in virtual time under test.
#pragma once

#include <cstdint>
#include <functional>

#include "base/clock.hpp"

namespace roboclean {

/// A single-threaded event loop: callbacks run one at a time, in time order.
class Executor : public Clock {
 public:
  using TimerId = uint64_t;
  using Callback = std::function<void()>;

  /// Runs @p fn once @p delay of monotonic time has passed: a step of the wall clock moves it
  /// neither earlier nor later. Polls, timeouts, backoff and heartbeats use this.
  /// @returns an id for cancel().
  virtual TimerId schedule_after(Duration delay, Callback fn) = 0;
  /// Runs @p fn when the wall clock reaches @p when (or as soon as possible if that is past):
  /// for times people set, such as a schedule at 06:00.
  /// @returns an id for cancel().
  virtual TimerId schedule_at(TimePoint when, Callback fn) = 0;
  /// Cancels a timer that has not fired yet; unknown ids are ignored.
  virtual void cancel(TimerId id) = 0;
  /// Runs @p fn soon, after the callback now running. Safe to call from any thread.
  virtual void post(Callback fn) = 0;
};

}  // namespace roboclean
