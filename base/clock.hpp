// The clock port: what time it is, injected everywhere so that the core runs in virtual time
// under test. SystemClock is the real one.
#pragma once

#include <chrono>

#include "base/time.hpp"

namespace roboclean {

/// The current time on both clocks.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Wall-clock time, for what people read: timestamps, schedules, deadlines. It may jump.
  virtual TimePoint now() const = 0;
  /// Monotonic time, for intervals: timeouts, backoff, periods. It never jumps.
  virtual SteadyTime steady_now() const = 0;
};

/// The system's clocks.
class SystemClock final : public Clock {
 public:
  TimePoint now() const override {
    return std::chrono::time_point_cast<Duration>(std::chrono::system_clock::now());
  }
  SteadyTime steady_now() const override {
    return std::chrono::time_point_cast<Duration>(std::chrono::steady_clock::now());
  }
};

}  // namespace roboclean
