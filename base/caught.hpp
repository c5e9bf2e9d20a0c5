// How many exceptions the barriers caught, per component: each one is a job that threw, was
// logged and dropped, and robocleand went on. /metrics and the status show these counts, so a
// barrier that catches again and again is seen, not only read in the log. Process-wide, like
// the loggers: the barriers sit on many threads in many components.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace roboclean {

// The components that have barriers; each is counted from 0 so that the metric always exists.
inline constexpr std::string_view kCaughtComponents[] = {
    "agents", "api", "neato", "neato_serial", "valetudo", "nir_station", "voice", "mqtt"};

/// Counts one caught exception of @p component (safe on any thread, never throws).
void count_caught(std::string_view component) noexcept;

/// Every component's count (the known ones included at 0).
std::map<std::string, uint64_t> caught_counts();

}  // namespace roboclean
