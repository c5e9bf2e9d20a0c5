// The ways people and servers write time: durations and times of day (base/time), and HTTP
// dates (neato_client/signing). The input is tried as each; what parses must format back to
// the same value.
#include <cstdlib>

#include "base/time.hpp"
#include "neato_client/signing.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  const std::string_view text = fuzz::as_text(data, size);
  if (auto d = parse_duration(text)) {
    auto again = parse_duration(format_duration(*d));
    if (!again || *again != *d) std::abort();
  }
  if (auto m = parse_time_of_day(text)) {
    if (*m < 0 || *m >= 24 * 60) std::abort();
  }
  TimePoint t{};
  if (neato::parse_http_date(text, t)) {
    TimePoint back{};
    if (!neato::parse_http_date(neato::http_date(t), back) || back != t) std::abort();
  }
  return 0;
}
