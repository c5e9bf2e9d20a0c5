// Factory time, real or virtual, in milliseconds on two clocks (docs/architecture.md, "Time"):
// TimePoint on the wall clock, for what people read (timestamps, deadlines, times of day), and
// SteadyTime on the monotonic clock, for every interval (timers, timeouts, backoff). And the few
// ways people write time (durations such as "1h30m", times of day such as "06:30").
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace roboclean {

using Duration = std::chrono::milliseconds;
using TimePoint = std::chrono::sys_time<Duration>;
using SteadyTime = std::chrono::time_point<std::chrono::steady_clock, Duration>;

// UTC as "2026-12-17T06:30:00.000Z" (ISO 8601), or without the milliseconds. Any TimePoint of
// the years 0000..9999 prints right; the calendar is computed in days, as fmt's chrono formatting
// would first convert to nanoseconds, which overflows after 2262.
std::string format_utc(TimePoint t, bool with_milliseconds = true);

// Time of day as "HH:MM", or "HH:MM:SS" when the seconds are not zero.
std::string format_clock(TimePoint t);

// "250ms", "5s", "2m", "1h", "1d" or combinations such as "1h30m"; nullopt for anything else.
std::optional<Duration> parse_duration(std::string_view text);
// The shortest of those spellings for `d`.
std::string format_duration(Duration d);
// "HH:MM" -> minutes after midnight.
std::optional<int32_t> parse_time_of_day(std::string_view text);

// The next local time of day `minutes` (after midnight) after `now`.
TimePoint next_time_of_day(TimePoint now, int32_t minutes);
// The latest one at or before `now`.
TimePoint last_time_of_day(TimePoint now, int32_t minutes);

}  // namespace roboclean
