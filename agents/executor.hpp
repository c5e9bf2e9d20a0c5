// Time and timers, injected everywhere so that the core runs in virtual time under test.
#pragma once

#include <cstdint>
#include <functional>

#include "agents/time.hpp"

namespace roboclean {

/// The current factory time.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual TimePoint now() const = 0;
};

/// A single-threaded event loop: callbacks run one at a time, in time order.
class Executor : public Clock {
 public:
  using TimerId = uint64_t;
  using Callback = std::function<void()>;

  /// Runs @p fn at @p when (or as soon as possible if that is past).
  /// @returns an id for cancel().
  virtual TimerId schedule_at(TimePoint when, Callback fn) = 0;
  /// Cancels a timer that has not fired yet; unknown ids are ignored.
  virtual void cancel(TimerId id) = 0;
  /// Runs @p fn soon, after the callback now running. Safe to call from any thread.
  virtual void post(Callback fn) = 0;

  TimerId schedule_after(Duration delay, Callback fn) {
    return schedule_at(now() + delay, std::move(fn));
  }
};

}  // namespace roboclean
