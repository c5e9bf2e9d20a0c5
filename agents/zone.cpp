#include "agents/zone.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

namespace roboclean {

Result<void> validate_zone(const Zone& zone, const Grid& grid) {
  const Rect& r = zone.rect;
  if (r.x1 <= r.x0 || r.y1 <= r.y0) {
    return fail(Errc::Invalid, fmt::format("zone {} ({}) is empty: X1 must exceed X and Y1 must "
                                           "exceed Y, got {}",
                                           zone.id, zone.name, to_string(r)));
  }
  if (r.x0 < 0 || r.y0 < 0 || r.x1 > grid.width() || r.y1 > grid.height()) {
    return fail(Errc::Invalid, fmt::format("zone {} ({}) {} lies outside the {}x{} map", zone.id,
                                           zone.name, to_string(r), grid.width(), grid.height()));
  }
  if (!first_free_cell(grid, r)) {
    return fail(Errc::Invalid, fmt::format("zone {} ({}) {} has no free cell: it is all obstacle",
                                           zone.id, zone.name, to_string(r)));
  }
  return {};
}

std::vector<Cell> sweep_order(const Grid& grid, const Rect& rect) {
  std::vector<Cell> cells;
  int32_t x0 = std::max(rect.x0, 0), x1 = std::min(rect.x1, grid.width());
  int32_t y0 = std::max(rect.y0, 0), y1 = std::min(rect.y1, grid.height());
  for (int32_t y = y0; y < y1; ++y) {
    bool left_to_right = (y - y0) % 2 == 0;
    for (int32_t k = 0; k < x1 - x0; ++k) {
      Cell c{left_to_right ? x0 + k : x1 - 1 - k, y};
      if (grid.at(c) != CellKind::Obstacle) cells.push_back(c);
    }
  }
  return cells;
}

std::optional<Cell> first_free_cell(const Grid& grid, const Rect& rect) {
  int32_t x0 = std::max(rect.x0, 0), x1 = std::min(rect.x1, grid.width());
  int32_t y0 = std::max(rect.y0, 0), y1 = std::min(rect.y1, grid.height());
  for (int32_t y = y0; y < y1; ++y) {
    bool left_to_right = (y - y0) % 2 == 0;
    for (int32_t k = 0; k < x1 - x0; ++k) {
      Cell c{left_to_right ? x0 + k : x1 - 1 - k, y};
      if (grid.at(c) != CellKind::Obstacle) return c;
    }
  }
  return std::nullopt;
}

namespace {
bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}
}  // namespace

const Zone* find_zone(const std::vector<Zone>& zones, std::string_view key) {
  for (const Zone& z : zones) {
    if (std::to_string(z.id) == key || iequals(z.name, key)) return &z;
  }
  for (const Zone& z : zones) {
    for (const auto& alias : z.aliases) {
      if (iequals(alias, key)) return &z;
    }
  }
  return nullptr;
}

}  // namespace roboclean
