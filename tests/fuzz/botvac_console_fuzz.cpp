// The emulated Botvac's command interpreter (simulator_backend/botvac/botvac_console): any line,
// between stretches of physics, must give one well-formed frame (ending in the 0x1A mark) and
// leave the robot somewhere finite on the floor. What `roboclean sim serial` hears from a
// terminal program is anything at all.
#include <cmath>
#include <cstdlib>
#include <string>

#include "agents/factory_map.hpp"
#include "simulator_backend/botvac/botvac_console.hpp"

namespace {

const roboclean::FactoryMap& floor_map() {
  static const roboclean::FactoryMap map =
      roboclean::parse_factory_map("6 4 1 0\nBEEEEE\nEEOOEE\nEEEEEE\nEEEEEE\n", "fuzz.map").value();
  return map;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  const FactoryMap& map = floor_map();
  sim::BotvacBody body(map.grid, map.grid.bases().front());
  sim::BotvacIdentity identity;
  identity.skey = "0123456789abcdef012345674";
  sim::BotvacConsole console(body, identity);
  const std::string input(reinterpret_cast<const char*>(data), size);
  size_t at = 0;
  for (int lines = 0; at <= input.size() && lines < 64; ++lines) {
    size_t nl = input.find('\n', at);
    if (nl == std::string::npos) nl = input.size();
    const std::string line = input.substr(at, nl - at);
    at = nl + 1;
    const std::string reply = console.answer(line);
    if (reply.empty() || reply.back() != '\x1a') std::abort();
    // A few hundred milliseconds of physics, as between two commands of a real session.
    console.advance(Duration(int64_t(line.size() % 7) * 100));
    const sim::Pose& p = body.pose();
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.theta)) std::abort();
  }
  return 0;
}
