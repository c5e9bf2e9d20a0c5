#include "agents/pathfinding.hpp"

#include <algorithm>

namespace roboclean {
namespace {

constexpr int kDx[4] = {1, -1, 0, 0};
constexpr int kDy[4] = {0, 0, 1, -1};

}  // namespace

namespace {

// The search behind both entry points; stops early once `remaining` targets have been reached.
std::vector<int32_t> breadth_first(const Grid& grid, Cell source,
                                   const std::vector<char>* is_target, size_t remaining) {
  std::vector<int32_t> dist(grid.cell_count(), kUnreachable);
  if (!grid.passable(source)) return dist;
  // Index arithmetic with the coordinates carried in the queue: no division per cell.
  const int32_t w = grid.width(), h = grid.height();
  std::vector<Cell> queue;
  queue.reserve(std::min<size_t>(grid.cell_count(), 1 << 16));
  size_t start = grid.index(source);
  dist[start] = 0;
  queue.push_back(source);
  if (is_target != nullptr && (*is_target)[start] != 0 && --remaining == 0) return dist;
  bool done = false;
  auto visit = [&](int32_t x, int32_t y, int32_t d) {
    size_t i = size_t(y) * size_t(w) + size_t(x);
    if (dist[i] != kUnreachable || grid.at_index(i) == CellKind::Obstacle) return;
    dist[i] = d;
    queue.push_back(Cell{x, y});
    if (is_target != nullptr && (*is_target)[i] != 0 && --remaining == 0) done = true;
  };
  for (size_t head = 0; head < queue.size() && !done; ++head) {
    Cell c = queue[head];
    int32_t next = dist[size_t(c.y) * size_t(w) + size_t(c.x)] + 1;
    if (c.x + 1 < w) visit(c.x + 1, c.y, next);
    if (c.x > 0) visit(c.x - 1, c.y, next);
    if (c.y + 1 < h) visit(c.x, c.y + 1, next);
    if (c.y > 0) visit(c.x, c.y - 1, next);
  }
  return dist;
}

}  // namespace

std::vector<int32_t> distance_field(const Grid& grid, Cell source) {
  return breadth_first(grid, source, nullptr, 0);
}

std::vector<int32_t> distances_to(const Grid& grid, Cell source, const std::vector<Cell>& targets) {
  std::vector<char> is_target(grid.cell_count(), 0);
  size_t count = 0;
  for (Cell t : targets) {
    if (grid.contains(t) && is_target[grid.index(t)] == 0) {
      is_target[grid.index(t)] = 1;
      ++count;
    }
  }
  std::vector<int32_t> field = breadth_first(grid, source, &is_target, count);
  std::vector<int32_t> out;
  out.reserve(targets.size());
  for (Cell t : targets)
    out.push_back(grid.contains(t) ? field[grid.index(t)] : kUnreachable);
  return out;
}

BreadthFirst::BreadthFirst(const Grid& grid)
    : grid_(&grid),
      seen_(grid.cell_count(), 0),
      wanted_(grid.cell_count(), 0),
      dist_(grid.cell_count(), 0) {
  queue_.reserve(grid.cell_count());
}

std::vector<int32_t> BreadthFirst::distances_to(Cell source, const std::vector<Cell>& targets) {
  const Grid& grid = *grid_;
  if (++stamp_ == 0) {  // wrapped: clear stale stamps once every 4 billion searches
    std::fill(seen_.begin(), seen_.end(), 0);
    std::fill(wanted_.begin(), wanted_.end(), 0);
    stamp_ = 1;
  }
  const uint32_t stamp = stamp_;
  size_t remaining = 0;
  for (Cell t : targets) {
    if (!grid.contains(t)) continue;
    uint32_t& w = wanted_[grid.index(t)];
    if (w != stamp) {
      w = stamp;
      ++remaining;
    }
  }
  const int32_t w = grid.width(), h = grid.height();
  queue_.clear();
  if (grid.passable(source) && remaining > 0) {
    const size_t start = grid.index(source);
    seen_[start] = stamp;
    dist_[start] = 0;
    queue_.push_back(source);
    if (wanted_[start] == stamp) --remaining;
  }
  // The coordinates ride in the queue: no division per cell.
  auto visit = [&](int32_t x, int32_t y, int32_t d) {
    const size_t i = size_t(y) * size_t(w) + size_t(x);
    if (seen_[i] == stamp || grid.at_index(i) == CellKind::Obstacle) return;
    seen_[i] = stamp;
    dist_[i] = d;
    queue_.push_back(Cell{x, y});
    if (wanted_[i] == stamp) --remaining;
  };
  for (size_t head = 0; head < queue_.size() && remaining > 0; ++head) {
    const Cell c = queue_[head];
    const int32_t next = dist_[size_t(c.y) * size_t(w) + size_t(c.x)] + 1;
    if (c.x + 1 < w) visit(c.x + 1, c.y, next);
    if (c.x > 0) visit(c.x - 1, c.y, next);
    if (c.y + 1 < h) visit(c.x, c.y + 1, next);
    if (c.y > 0) visit(c.x, c.y - 1, next);
  }
  std::vector<int32_t> out;
  out.reserve(targets.size());
  for (Cell t : targets) {
    const size_t i = grid.contains(t) ? grid.index(t) : 0;
    out.push_back(grid.contains(t) && seen_[i] == stamp ? dist_[i] : kUnreachable);
  }
  return out;
}

RouteFinder::RouteFinder(const Grid& grid) : grid_(&grid), slots_(grid.cell_count()) {}

bool RouteFinder::search(Cell from, Cell to) {
  const Grid& grid = *grid_;
  if (!grid.passable(from) || !grid.passable(to)) return false;
  if (++stamp_ == 0) {  // wrapped: clear stale stamps once every 4 billion searches
    for (Slot& slot : slots_)
      slot.stamp = 0;
    stamp_ = 1;
  }
  const uint32_t start = uint32_t(grid.index(from));
  const uint32_t goal = uint32_t(grid.index(to));
  const int32_t f0 = manhattan(from, to);
  for (auto& bucket : buckets_)
    bucket.clear();
  auto push = [&](int32_t g, uint32_t i, Cell at) {
    const size_t k = size_t(g + manhattan(at, to) - f0) / 2;
    if (k >= buckets_.size()) buckets_.resize(k + 1);
    buckets_[k].push_back({g, i});
  };
  slots_[start] = Slot{stamp_, 0, start};
  push(0, start, from);
  for (size_t k = 0; k < buckets_.size(); ++k) {
    // Not a reference: a push may grow buckets_.
    while (!buckets_[k].empty()) {
      const Node node = buckets_[k].back();
      buckets_[k].pop_back();
      if (node.g != slots_[node.index].cost) continue;  // stale entry
      if (node.index == goal) return true;
      const Cell c = grid.cell_at(node.index);
      for (int d = 0; d < 4; ++d) {
        const Cell n{c.x + kDx[d], c.y + kDy[d]};
        if (!grid.passable(n)) continue;
        const uint32_t i = uint32_t(grid.index(n));
        if (blocked_ != nullptr && (*blocked_)[i] != 0 && i != goal) continue;
        const int32_t g = node.g + 1;
        Slot& slot = slots_[i];
        if (slot.stamp == stamp_ && slot.cost <= g) continue;
        slot = Slot{stamp_, g, node.index};
        push(g, i, n);
      }
    }
  }
  return false;
}

std::optional<int32_t> RouteFinder::distance(Cell from, Cell to) {
  if (from == to) return grid_->passable(from) ? std::optional<int32_t>(0) : std::nullopt;
  if (!search(from, to)) return std::nullopt;
  return slots_[grid_->index(to)].cost;
}

std::optional<std::vector<Cell>> RouteFinder::route(Cell from, Cell to) {
  if (from == to) {
    return grid_->passable(from) ? std::optional<std::vector<Cell>>(std::vector<Cell>{})
                                 : std::nullopt;
  }
  if (!search(from, to)) return std::nullopt;
  std::vector<Cell> cells;
  uint32_t start = uint32_t(grid_->index(from));
  for (uint32_t i = uint32_t(grid_->index(to)); i != start; i = slots_[i].parent) {
    cells.push_back(grid_->cell_at(i));
  }
  std::reverse(cells.begin(), cells.end());
  return cells;
}

}  // namespace roboclean
