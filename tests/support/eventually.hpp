// Waiting in tests: poll an observable condition instead of sleeping for a guessed time.
//
//   ASSERT_TRUE(eventually([&] { return done(); }, 5s)) << "what we waited for";
//
// Every timeout here is multiplied by the environment variable ROBOCLEAN_TEST_TIMEOUT_SCALE, a
// positive number (default 1), so slow machines and sanitizer builds get more time without
// editing tests: ROBOCLEAN_TEST_TIMEOUT_SCALE=4 ctest ...
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace roboclean::testing {

// The factor from ROBOCLEAN_TEST_TIMEOUT_SCALE; throws (failing the test, with the reason) on a
// value that is not a positive number.
inline double timeout_scale() {
  static const double scale = [] {
    const char* text = std::getenv("ROBOCLEAN_TEST_TIMEOUT_SCALE");
    if (text == nullptr || *text == '\0') return 1.0;
    char* end = nullptr;
    double v = std::strtod(text, &end);
    if (*end != '\0' || !std::isfinite(v) || v <= 0) {
      throw std::invalid_argument(std::string("ROBOCLEAN_TEST_TIMEOUT_SCALE=\"") + text +
                                  "\": expected a positive number such as 1 or 2.5");
    }
    return v;
  }();
  return scale;
}

// @p d times the timeout scale, in milliseconds (never less than @p d).
template <class Rep, class Period>
std::chrono::milliseconds scaled(std::chrono::duration<Rep, Period> d) {
  auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(d);
  return std::max(ms,
                  std::chrono::milliseconds(std::llround(double(ms.count()) * timeout_scale())));
}

// Polls @p predicate until it holds or scaled(@p timeout) has passed on the steady clock; the
// pause between polls grows from 1 ms to 50 ms. Checks once more at the deadline.
template <class Predicate, class Rep, class Period>
bool eventually(Predicate&& predicate, std::chrono::duration<Rep, Period> timeout) {
  const auto deadline = std::chrono::steady_clock::now() + scaled(timeout);
  auto pause = std::chrono::milliseconds(1);
  while (std::chrono::steady_clock::now() < deadline) {
    if (predicate()) return true;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
        pause, deadline - std::chrono::steady_clock::now()));
    pause = std::min(pause * 2, std::chrono::milliseconds(50));
  }
  return bool(predicate());
}

}  // namespace roboclean::testing
