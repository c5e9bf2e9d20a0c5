// Zones in TOML (daemon/config/zones_file): any document gets zones or located errors, checked
// against the example factory map and without a map.
#include <cstdlib>

#include "agents/factory_map.hpp"
#include "daemon/config/zones_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

const roboclean::Grid& example_grid() {
  static const roboclean::FactoryMap map = [] {
    auto m = roboclean::parse_factory_map(roboclean::fuzz::source_file("config/factory.map"),
                                          "factory.map");
    if (!m) std::abort();
    return std::move(*m);
  }();
  return map.grid;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  auto doc = config::parse_toml(fuzz::as_text(data, size), "fuzz.zones.toml");
  if (!doc) return 0;
  for (const Grid* grid : {&example_grid(), static_cast<const Grid*>(nullptr)}) {
    config::ErrorList errors("fuzz.zones.toml");
    auto zones = config::parse_zones(*doc, grid, errors);
    if (grid != nullptr && errors.empty()) {
      for (const Zone& z : zones)
        if (!validate_zone(z, *grid)) std::abort();  // accepted, yet not on the map
    }
    (void)errors.joined();
  }
  return 0;
}
