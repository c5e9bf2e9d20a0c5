#include "agents/grid.hpp"

#include <stdexcept>
#include <utility>

namespace roboclean {

Grid::Grid(int32_t width, int32_t height, std::vector<CellKind> cells)
    : width_(width), height_(height), cells_(std::move(cells)) {
  if (width < 0 || height < 0 || cells_.size() != size_t(width) * size_t(height)) {
    throw std::invalid_argument("grid cells do not match its size");
  }
  for (size_t i = 0; i < cells_.size(); ++i) {
    if (cells_[i] == CellKind::Base) bases_.push_back(cell_at(i));
  }
}

std::string to_string(Cell c) {
  return "(" + std::to_string(c.x) + "," + std::to_string(c.y) + ")";
}

std::string to_string(const Rect& r) {
  return std::to_string(r.x0) + " " + std::to_string(r.y0) + " " + std::to_string(r.x1) + " " +
         std::to_string(r.y1);
}

Cell base_exit(const Grid& grid, Cell base) {
  for (const Cell d : {Cell{1, 0}, Cell{0, 1}, Cell{-1, 0}, Cell{0, -1}}) {
    const Cell n{base.x + d.x, base.y + d.y};
    if (grid.passable(n)) return n;
  }
  return base;
}

}  // namespace roboclean
