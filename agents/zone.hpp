// Cleaning zones (docs/architecture.md, "The factory model").
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agents/geometry.hpp"
#include "agents/grid.hpp"
#include "base/result.hpp"

namespace roboclean {

using ZoneId = int64_t;

struct Zone {
  ZoneId id = 0;
  std::string name;
  std::vector<std::string> aliases;  // the words people say: "next to the coffee roaster"
  Rect rect;
  friend bool operator==(const Zone&, const Zone&) = default;
};

// Checks a zone against a grid: non-empty, inside the map, at least one free cell.
Result<void> validate_zone(const Zone& zone, const Grid& grid);

// The zone's cells in reverse-S order (top row left to right, next row right to left, ...),
// obstacle cells skipped.
std::vector<Cell> sweep_order(const Grid& grid, const Rect& rect);

// The first free cell of the sweep, where a robot starts cleaning.
std::optional<Cell> first_free_cell(const Grid& grid, const Rect& rect);

// Finds a zone by id (as text), name or alias, case-insensitively.
const Zone* find_zone(const std::vector<Zone>& zones, std::string_view key);

}  // namespace roboclean
