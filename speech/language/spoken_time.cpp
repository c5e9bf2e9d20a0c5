// Deadlines as people say them: times of day ("by 3 pm", "before noon", "half past 3") and
// spans ("within 20 minutes", "in the next hour", "two and a half hours").
#include "speech/language/spoken_time.hpp"

#include <algorithm>
#include <chrono>

namespace roboclean::speech {
namespace {

// Minutes after midnight for "3 pm", "3:30", "15 30", "noon", "half past 3" at w[i..]; the
// number of words used goes to @p used. @p ambiguous: no am/pm on an hour up to 12.
std::optional<int32_t> time_of_day(const Words& w, size_t i, size_t& used, bool& ambiguous) {
  ambiguous = false;
  if (i >= w.size()) return std::nullopt;
  if (w[i] == "noon" || w[i] == "midday") return used = 1, 12 * 60;
  if (w[i] == "midnight") return used = 1, 0;
  size_t j = i;
  int32_t extra = 0;
  bool to = false;
  if (w[j] == "half" && j + 2 < w.size() && w[j + 1] == "past") {
    extra = 30;
    j += 2;
  } else if (w[j] == "quarter" && j + 2 < w.size() && (w[j + 1] == "past" || w[j + 1] == "to")) {
    to = w[j + 1] == "to";
    extra = to ? -15 : 15;
    j += 2;
  }
  int64_t h = -1, m = 0;
  if (auto colon = w[j].find(':'); colon != std::string::npos) {
    auto hh = as_number(std::string_view(w[j]).substr(0, colon));
    auto mm = as_number(std::string_view(w[j]).substr(colon + 1));
    if (!hh || !mm) return std::nullopt;
    h = *hh;
    m = *mm;
    ++j;
  } else if (auto n = as_number(w[j])) {
    h = *n;
    ++j;
    if (j < w.size()) {
      if (auto mm = as_number(w[j]); mm && *mm < 60 && extra == 0) {
        m = *mm;  // "three thirty"
        ++j;
      } else if (w[j] == "oclock") {
        ++j;
      }
    }
  } else {
    return std::nullopt;
  }
  if (h > 23 || m > 59) return std::nullopt;
  bool pm = false, am = false;
  if (j < w.size() && (w[j] == "pm" || w[j] == "am")) {
    pm = w[j] == "pm";
    am = w[j] == "am";
    ++j;
  } else if (j + 1 < w.size() && w[j] == "in" && w[j + 1] == "the" && j + 2 < w.size()) {
    pm = w[j + 2] == "afternoon" || w[j + 2] == "evening";
    am = w[j + 2] == "morning";
    if (pm || am) j += 3;
  }
  if ((pm || am) && (h < 1 || h > 12)) return std::nullopt;
  if (pm && h < 12) h += 12;
  if (am && h == 12) h = 0;
  ambiguous = !pm && !am && h >= 1 && h <= 12;
  used = j - i;
  int32_t minutes = int32_t(h * 60 + m) + extra;
  return (minutes + 24 * 60) % (24 * 60);
}

// "20 minutes", "an hour", "half an hour", "2 and a half hours" at w[i..].
std::optional<Duration> duration_at(const Words& w, size_t i, size_t& used) {
  using namespace std::chrono;
  if (i >= w.size()) return std::nullopt;
  auto unit = [](std::string_view u) -> std::optional<Duration> {
    if (u == "minute" || u == "minutes" || u == "min" || u == "mins") return minutes(1);
    if (u == "hour" || u == "hours" || u == "hr" || u == "hrs") return hours(1);
    if (u == "second" || u == "seconds") return seconds(1);
    return std::nullopt;
  };
  if (i + 2 < w.size() && w[i] == "half" && (w[i + 1] == "an" || w[i + 1] == "a") &&
      w[i + 2] == "hour") {
    used = 3;
    return minutes(30);
  }
  if (i + 1 < w.size() && w[i] == "a" && w[i + 1] == "quarter") {
    if (i + 4 < w.size() && w[i + 2] == "of" && w[i + 3] == "an" && w[i + 4] == "hour") {
      used = 5;
      return minutes(15);
    }
  }
  double count = 0;
  size_t j = i;
  if (w[j] == "an" || w[j] == "a" || w[j] == "one") {
    count = 1;
    ++j;
  } else if (auto n = as_number(w[j])) {
    count = double(*n);
    ++j;
  } else {
    return std::nullopt;
  }
  if (j + 3 < w.size() && w[j] == "and" && w[j + 1] == "a" && w[j + 2] == "half") {
    count += 0.5;  // "two and a half hours"
    j += 3;
  }
  if (j >= w.size()) return std::nullopt;
  auto u = unit(w[j]);
  if (!u) return std::nullopt;
  ++j;
  if (j + 2 < w.size() + 0 && w[j] == "and" && w[j + 1] == "a" && w[j + 2] == "half") {
    count += 0.5;  // "an hour and a half"
    j += 3;
  }
  if (count > 7 * 24 * 60) return std::nullopt;
  used = j - i;
  return Duration(int64_t(count * double(u->count())));
}

}  // namespace

// Deadlines: "by 3 pm", "before noon", "within 20 minutes", "in the next hour".
std::optional<TimePoint> take_deadline(Words& w, TimePoint now, std::string& bad) {
  for (size_t i = 0; i < w.size(); ++i) {
    if (w[i] == "by" || w[i] == "before" || w[i] == "until" || w[i] == "at") {
      size_t used = 0;
      bool ambiguous = false;
      if (auto m = time_of_day(w, i + 1, used, ambiguous)) {
        TimePoint t = next_time_of_day(now, *m);
        if (ambiguous) t = std::min(t, next_time_of_day(now, (*m + 12 * 60) % (24 * 60)));
        w.erase(w.begin() + long(i), w.begin() + long(i + 1 + used));
        return t;
      }
    }
    if (w[i] == "within" || w[i] == "in") {
      size_t from = i + 1;
      if (from + 1 < w.size() && w[from] == "the" && w[from + 1] == "next") from += 2;
      if (from < w.size() && (w[from] == "hour" || w[from] == "minute") && from == i + 3) {
        w.erase(w.begin() + long(i), w.begin() + long(from + 1));  // "in the next hour"
        return now + std::chrono::hours(1);
      }
      size_t used = 0;
      if (auto d = duration_at(w, from, used)) {
        if (*d <= Duration::zero()) {
          bad = "a deadline must be in the future";
          return std::nullopt;
        }
        w.erase(w.begin() + long(i), w.begin() + long(from + used));
        return now + *d;
      }
    }
  }
  return std::nullopt;
}

}  // namespace roboclean::speech
