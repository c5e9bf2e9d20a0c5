// The factory map text format (agents/factory_map): any text gets a map or a located error.
#include <cstdlib>

#include "agents/factory_map.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  auto map = parse_factory_map(fuzz::as_text(data, size), "fuzz.map");
  if (map) {
    // Touch what the parser promised: every cell of the grid it sized.
    const Grid& g = map->grid;
    int64_t free_cells = 0;
    for (int32_t y = 0; y < g.height(); ++y)
      for (int32_t x = 0; x < g.width(); ++x)
        free_cells += g.passable({x, y}) ? 1 : 0;
    if (free_cells > int64_t(g.width()) * g.height()) std::abort();
  } else if (map.error().message.find("fuzz.map") == std::string::npos) {
    std::abort();  // an error that does not say where
  }
  return 0;
}
