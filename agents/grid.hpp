// The factory floor as a grid of 33 cm cells.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "agents/geometry.hpp"

namespace roboclean {

// The side of a cell: a robot's width (a Botvac is about 32 cm across).
inline constexpr double kCellMm = 330.0;

enum class CellKind : uint8_t { Empty, Obstacle, Base };

class Grid {
 public:
  Grid() = default;
  // cells.size() must equal width * height (row-major).
  Grid(int32_t width, int32_t height, std::vector<CellKind> cells);

  int32_t width() const { return width_; }
  int32_t height() const { return height_; }
  size_t cell_count() const { return cells_.size(); }

  bool contains(Cell c) const { return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_; }
  size_t index(Cell c) const { return size_t(c.y) * size_t(width_) + size_t(c.x); }
  Cell cell_at(size_t index) const {
    return Cell{int32_t(index % size_t(width_)), int32_t(index / size_t(width_))};
  }
  CellKind at(Cell c) const { return cells_[index(c)]; }
  CellKind at_index(size_t i) const { return cells_[i]; }
  bool passable(Cell c) const { return contains(c) && at(c) != CellKind::Obstacle; }

  // Base stations in row-major order; robot i (1-based) owns bases()[i - 1].
  const std::vector<Cell>& bases() const { return bases_; }

 private:
  int32_t width_ = 0;
  int32_t height_ = 0;
  std::vector<CellKind> cells_;
  std::vector<Cell> bases_;
};

// The free cell next to @p base that a robot leaves it by and faces out to: the first of east,
// south, west and north that is passable (the base itself when none is).
Cell base_exit(const Grid& grid, Cell base);

}  // namespace roboclean
