// Factory time: milliseconds on the system clock's epoch, real or virtual.
#pragma once

#include <chrono>
#include <string>

namespace roboclean {

using Duration = std::chrono::milliseconds;
using TimePoint = std::chrono::sys_time<Duration>;

// Time of day as "HH:MM", or "HH:MM:SS" when the seconds are not zero.
std::string format_clock(TimePoint t);

}  // namespace roboclean
