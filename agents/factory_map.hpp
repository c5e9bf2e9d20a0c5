// The paper's map text format (docs/architecture.md, "The factory model").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "agents/grid.hpp"
#include "base/result.hpp"

namespace roboclean {

struct FactoryMap {
  Grid grid;
  int32_t robot_count = 0;
  int32_t step_ms = 0;  // real-time pacing; virtual-time runs ignore it
};

// Limits checked on the header, before any cell is allocated.
inline constexpr int64_t kMaxMapSide = 10'000;
inline constexpr int64_t kMaxMapCells = 16'000'000;
inline constexpr int64_t kMaxRobots = 10'000;

// Parses a map; `source` names the file in errors, which read "source:line:column: reason".
Result<FactoryMap> parse_factory_map(std::string_view text, std::string_view source);

}  // namespace roboclean
