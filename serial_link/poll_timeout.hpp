// Deadlines of the link code as poll(2) timeouts.
#pragma once

#include "base/clock.hpp"

namespace roboclean {

// Milliseconds until `deadline` for poll(2): 0 when past, capped so an int cannot overflow.
inline int poll_timeout_ms(const Clock& clock, SteadyTime deadline) {
  auto left = (deadline - clock.steady_now()).count();
  if (left <= 0) return 0;
  return left > 3'600'000 ? 3'600'000 : static_cast<int>(left);
}

}  // namespace roboclean
