// Shortest 4-connected routes around obstacles.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "agents/grid.hpp"

namespace roboclean {

inline constexpr int32_t kUnreachable = -1;

// Breadth-first distances from `source` to every cell (kUnreachable where no route exists).
std::vector<int32_t> distance_field(const Grid& grid, Cell source);

// Breadth-first distances from `source` to each of `targets` (kUnreachable where no route
// exists); the search stops as soon as every target is reached.
std::vector<int32_t> distances_to(const Grid& grid, Cell source, const std::vector<Cell>& targets);

// The same search with its buffers kept between calls: a visit stamp per cell instead of a
// fresh field, so that repeated searches on a large map neither allocate nor clear it.
class BreadthFirst {
 public:
  explicit BreadthFirst(const Grid& grid);
  // As distances_to().
  std::vector<int32_t> distances_to(Cell source, const std::vector<Cell>& targets);

 private:
  const Grid* grid_;
  std::vector<uint32_t> seen_;    // == stamp_: visited in this search
  std::vector<uint32_t> wanted_;  // == stamp_: a target of this search
  std::vector<int32_t> dist_;     // valid where seen_ == stamp_
  std::vector<Cell> queue_;
  uint32_t stamp_ = 0;
};

// Reusable A* search; keeps its buffers between calls so repeated queries do not allocate.
class RouteFinder {
 public:
  explicit RouteFinder(const Grid& grid);

  // Number of steps on a shortest route, or nullopt when `to` cannot be reached.
  std::optional<int32_t> distance(Cell from, Cell to);
  // The cells after `from` up to and including `to`; empty when from == to.
  std::optional<std::vector<Cell>> route(Cell from, Cell to);
  // Cells no route may cross (one flag per cell; null: none), except where it starts or ends.
  // The mask must outlive its use.
  void set_blocked(const std::vector<char>* blocked) { blocked_ = blocked; }

 private:
  bool search(Cell from, Cell to);

  // What a search knows of a cell, together: one cache line touched per neighbour, not three.
  struct Slot {
    uint32_t stamp = 0;  // the search that last reached it
    int32_t cost = 0;
    uint32_t parent = 0;
  };
  // A* open list as buckets of equal f = g + h (with unit steps and the Manhattan distance, f
  // grows by 0 or 2 a step: bucket k holds f = h(start) + 2k), each taken last in, first out,
  // which prefers the deeper nodes and keeps A* on open floors close to a straight walk. Kept
  // between searches for their capacity.
  struct Node {
    int32_t g;
    uint32_t index;
  };
  const Grid* grid_;
  const std::vector<char>* blocked_ = nullptr;
  std::vector<Slot> slots_;
  std::vector<std::vector<Node>> buckets_;
  uint32_t stamp_ = 0;
};

}  // namespace roboclean
