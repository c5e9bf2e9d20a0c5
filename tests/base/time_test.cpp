// UTC timestamps as the API, the record and the allergen log print them.
#include "base/time.hpp"

#include <gtest/gtest.h>

namespace roboclean {
namespace {

TimePoint utc(int y, unsigned mo, unsigned d, Duration since_midnight) {
  using namespace std::chrono;
  return TimePoint(sys_days(year_month_day{year(y), month(mo), day(d)}).time_since_epoch() +
                   since_midnight);
}

TEST(FormatUtc, PrintsIso8601WithOrWithoutMilliseconds) {
  using namespace std::chrono_literals;
  TimePoint t = utc(2026, 12, 17, 6h + 30min + 5s + 42ms);
  EXPECT_EQ(format_utc(t), "2026-12-17T06:30:05.042Z");
  EXPECT_EQ(format_utc(t, false), "2026-12-17T06:30:05Z");
  EXPECT_EQ(format_utc(TimePoint{}), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(format_utc(TimePoint{} - 1ms), "1969-12-31T23:59:59.999Z");
}

TEST(FormatUtc, YearsPastTheNanosecondRangeStillPrint) {
  // Year 2262 is where a nanosecond count overflows int64 (a fuzzer's "to=3099-01-01" did that).
  using namespace std::chrono_literals;
  EXPECT_EQ(format_utc(utc(3099, 1, 1, 0ms)), "3099-01-01T00:00:00.000Z");
  EXPECT_EQ(format_utc(utc(9999, 12, 31, 24h - 1ms)), "9999-12-31T23:59:59.999Z");
}

}  // namespace
}  // namespace roboclean
