// Grid coordinates: x is the column from the left, y the row from the top.
#pragma once

#include <cstdint>
#include <string>

namespace roboclean {

struct Cell {
  int32_t x = 0;
  int32_t y = 0;
  friend bool operator==(Cell, Cell) = default;
};

// Half-open rectangle: covers x0 <= x < x1, y0 <= y < y1 (the paper's X Y X1 Y1).
struct Rect {
  int32_t x0 = 0;
  int32_t y0 = 0;
  int32_t x1 = 0;
  int32_t y1 = 0;
  friend bool operator==(const Rect&, const Rect&) = default;

  // Widened before subtracting: x1 - x0 of two int32 coordinates can overflow.
  int64_t area() const { return x1 > x0 && y1 > y0 ? (int64_t{x1} - x0) * (int64_t{y1} - y0) : 0; }
  bool contains(Cell c) const { return c.x >= x0 && c.x < x1 && c.y >= y0 && c.y < y1; }
};

inline int32_t manhattan(Cell a, Cell b) {
  return (a.x > b.x ? a.x - b.x : b.x - a.x) + (a.y > b.y ? a.y - b.y : b.y - a.y);
}

std::string to_string(Cell c);
std::string to_string(const Rect& r);

}  // namespace roboclean
