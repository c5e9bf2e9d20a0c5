// What people say (the text endpoint, the dashboard, the CLI and the recogniser's output):
// parse_command on a few factory zones and robots. Whatever it makes of the text, the intent
// may only name zones and robots that exist, and describe() must take it.
#include <algorithm>
#include <cstdlib>

#include "speech/language/parser.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  using namespace roboclean::speech;
  static const ParseContext context = [] {
    ParseContext c;
    c.zones = {{1, "oven hall", {"by the oven"}, {0, 0, 4, 4}},
               {2, "roaster", {"next to the coffee roaster", "coffee corner"}, {5, 0, 9, 4}},
               {3, "line 2", {"packing aisle", "line two"}, {0, 5, 9, 9}}};
    c.robots = {{1, ""}, {2, "botvac two"}, {3, ""}};
    c.now = TimePoint(std::chrono::hours(24 * 365 * 54));
    c.here_zone = 3;
    return c;
  }();
  const std::string_view text = fuzz::as_text(data, size);
  Intent i = parse_command(text, context);
  for (ZoneId z : i.zones) {
    if (std::none_of(context.zones.begin(), context.zones.end(),
                     [&](const Zone& known) { return known.id == z; }))
      std::abort();
  }
  if (i.robot && (*i.robot < 1 || *i.robot > 3)) std::abort();
  if (describe(i).empty()) std::abort();
  return 0;
}
