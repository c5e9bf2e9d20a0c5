// The real factory clock for the link code (tests inject their own Clock).
#pragma once

#include <chrono>

#include "agents/executor.hpp"

namespace roboclean::nir {

class SystemClock final : public Clock {
 public:
  TimePoint now() const override {
    return std::chrono::time_point_cast<Duration>(std::chrono::system_clock::now());
  }
};

// Milliseconds until `deadline` for poll(2): 0 when past, capped so an int cannot overflow.
inline int poll_timeout_ms(const Clock& clock, TimePoint deadline) {
  auto left = (deadline - clock.now()).count();
  if (left <= 0) return 0;
  return left > 3'600'000 ? 3'600'000 : static_cast<int>(left);
}

}  // namespace roboclean::nir
