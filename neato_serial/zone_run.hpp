// A zone clean on our own navigation: along a shortest route of cells to the zone, the reverse-S
// sweep the simulator uses with the brush and the vacuum on, and back to the cell in front of
// the base. A cell the robot bumps into though the map shows it free, or sees a drop in, is
// skipped and reported, and the route goes around it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "agents/geometry.hpp"
#include "agents/grid.hpp"
#include "agents/pathfinding.hpp"
#include "neato_serial/driver.hpp"

namespace roboclean::neato_serial {

struct RunReport {
  Arrival end = Arrival::Arrived;  // Arrived: the whole way done
  std::vector<Cell> skipped;       // cells found blocked, left out
  std::vector<Cell> drops;         // those of them where the floor drops away
  std::string why;                 // for an end other than Arrived
};

class Navigator {
 public:
  Navigator(Driver& driver, const Grid& grid);

  // Along a shortest route of cell centres to @p target.
  Result<RunReport> drive_to(Cell target, const Driver::Check& check);
  // The sweep of @p rect from its cell @p from (of sweep_order); @p swept runs after each cell
  // with the count done. The cleaning motors run from the first cell to the last.
  Result<RunReport> sweep(const Rect& rect, int32_t from, const Driver::Check& check,
                          const std::function<void(int32_t)>& swept);
  // Cells found blocked in this robot's runs, avoided by its routes until cleared.
  const std::vector<char>& blocked() const { return blocked_; }
  void clear_blocked() {
    blocked_.assign(blocked_.size(), 0);
    drops_.assign(drops_.size(), 0);
  }

 private:
  Result<RunReport> follow(Cell target, const Driver::Check& check, RunReport& report);
  bool block(Cell c, RunReport& report);  // false: it was already
  // Where to drive in @p c: its centre, moved away from known drops beside it (a turn on the
  // spot there keeps the wheels off the edge even with the pose a few centimetres out).
  std::pair<double, double> waypoint(Cell c) const;
  size_t index(Cell c) const { return size_t(c.y) * size_t(grid_.width()) + size_t(c.x); }

  Driver& driver_;
  const Grid& grid_;
  RouteFinder routes_;
  std::vector<char> blocked_;
  std::vector<char> drops_;
};

}  // namespace roboclean::neato_serial
