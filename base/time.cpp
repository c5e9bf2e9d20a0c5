#include "base/time.hpp"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cstdint>
#include <ctime>

namespace roboclean {

std::string format_utc(TimePoint t, bool with_milliseconds) {
  using namespace std::chrono;
  const sys_days day = floor<days>(t);
  const year_month_day date{day};
  const hh_mm_ss time{t - day};
  std::string out = fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}", int(date.year()),
                                unsigned(date.month()), unsigned(date.day()), time.hours().count(),
                                time.minutes().count(), time.seconds().count());
  if (with_milliseconds) out += fmt::format(".{:03}", time.subseconds().count());
  return out + "Z";
}

std::string format_clock(TimePoint t) {
  auto since_midnight = t - std::chrono::floor<std::chrono::days>(t);
  auto minutes = std::chrono::duration_cast<std::chrono::minutes>(since_midnight).count();
  auto seconds = std::chrono::duration_cast<std::chrono::seconds>(since_midnight).count() % 60;
  if (seconds != 0) return fmt::format("{:02}:{:02}:{:02}", minutes / 60, minutes % 60, seconds);
  return fmt::format("{:02}:{:02}", minutes / 60, minutes % 60);
}

std::optional<Duration> parse_duration(std::string_view text) {
  if (text.empty()) return std::nullopt;
  int64_t total = 0;
  size_t i = 0;
  while (i < text.size()) {
    int64_t n = 0;
    auto [end, ec] = std::from_chars(text.data() + i, text.data() + text.size(), n);
    if (ec != std::errc() || n < 0) return std::nullopt;
    i = size_t(end - text.data());
    size_t unit_start = i;
    while (i < text.size() && std::isalpha(static_cast<unsigned char>(text[i])))
      ++i;
    std::string_view unit = text.substr(unit_start, i - unit_start);
    int64_t scale = unit == "ms"  ? 1
                    : unit == "s" ? 1000
                    : unit == "m" ? 60'000
                    : unit == "h" ? 3'600'000
                    : unit == "d" ? 86'400'000
                                  : 0;
    if (scale == 0 || n > INT64_MAX / scale / 2) return std::nullopt;
    total += n * scale;
    // So that the sum cannot overflow, and format_duration's spelling parses again.
    if (total > INT64_MAX / 2) return std::nullopt;
  }
  return Duration{total};
}

std::optional<int32_t> parse_time_of_day(std::string_view text) {
  int h = 0, m = 0;
  if (text.size() != 5 || text[2] != ':') return std::nullopt;
  auto a = std::from_chars(text.data(), text.data() + 2, h);
  auto b = std::from_chars(text.data() + 3, text.data() + 5, m);
  if (a.ec != std::errc() || b.ec != std::errc() || a.ptr != text.data() + 2 ||
      b.ptr != text.data() + 5 || h < 0 || h > 23 || m < 0 || m > 59) {
    return std::nullopt;
  }
  return h * 60 + m;
}

std::string format_duration(Duration d) {
  int64_t ms = d.count();
  if (ms % 3'600'000 == 0) return fmt::format("{}h", ms / 3'600'000);
  if (ms % 60'000 == 0) return fmt::format("{}m", ms / 60'000);
  if (ms % 1000 == 0) return fmt::format("{}s", ms / 1000);
  return fmt::format("{}ms", ms);
}

TimePoint next_time_of_day(TimePoint now, int32_t minutes) {
  std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm local{};
  localtime_r(&t, &local);
  local.tm_hour = minutes / 60;
  local.tm_min = minutes % 60;
  local.tm_sec = 0;
  local.tm_isdst = -1;
  for (int day = 0; day < 3; ++day) {
    std::tm candidate = local;
    candidate.tm_mday += day;
    std::time_t c = std::mktime(&candidate);
    auto tp = std::chrono::time_point_cast<Duration>(std::chrono::system_clock::from_time_t(c));
    if (tp > now) return tp;
  }
  return now + std::chrono::hours(24);
}

TimePoint last_time_of_day(TimePoint now, int32_t minutes) {
  // The next one after a day ago, stepped back a day if it is still ahead (DST-safe enough:
  // mktime normalises the wall-clock time).
  TimePoint next = next_time_of_day(now - std::chrono::hours(24), minutes);
  return next <= now ? next : next - std::chrono::hours(24);
}

}  // namespace roboclean
