// The paper's time estimates (section 3.1/3.3), in simulator steps.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "agents/grid.hpp"
#include "agents/pathfinding.hpp"
#include "base/result.hpp"

namespace roboclean {

inline constexpr int64_t kCleanStepsPerCell = 10;  // the vacuum makes a robot ten times slower

struct Estimate {
  int64_t move = 0;   // MoveTime: position -> base -> zone's first free cell
  int64_t clean = 0;  // CleanTime: 10 x zone size
  int64_t out = 0;    // the base -> zone part of MoveTime (all a real robot's estimate has)
  // Finer figures for strategies that want them (the paper's fields above stay as they are):
  int64_t sweep = 0;  // 10 x the zone's free cells, plus detours around obstacle cells
  int64_t back = 0;   // from the sweep's last cell home to the base
};

// Caches, per zone, the route length from every base to the zone's first free cell, so that
// bids for many robots cost a table look-up. The grid must outlive the estimator.
class Estimator {
 public:
  explicit Estimator(const Grid& grid);

  static int64_t clean_time(const Rect& zone) { return kCleanStepsPerCell * zone.area(); }

  // Route length from base `base_index` (0-based) to the zone's first free cell.
  Result<int64_t> base_to_zone(size_t base_index, const Rect& zone);
  // Route length from an arbitrary position back to a base.
  Result<int64_t> to_base(Cell position, size_t base_index);
  // MoveTime + CleanTime for a robot at `position` that belongs to base `base_index`.
  Result<Estimate> estimate(Cell position, size_t base_index, const Rect& zone);

 private:
  struct RectHash {
    size_t operator()(const Rect& r) const {
      uint64_t a = (uint64_t(uint32_t(r.x0)) << 32) | uint32_t(r.y0);
      uint64_t b = (uint64_t(uint32_t(r.x1)) << 32) | uint32_t(r.y1);
      return std::hash<uint64_t>()(a * 0x9e3779b97f4a7c15ULL ^ b);
    }
  };
  struct ZoneFacts {
    std::vector<int32_t> entry_to_base;  // per base
    std::vector<int32_t> exit_to_base;   // per base, from the sweep's last cell
    int64_t sweep = 0;
  };
  const ZoneFacts* facts(const Rect& zone);

  const Grid* grid_;
  RouteFinder routes_;
  BreadthFirst searches_;
  std::unordered_map<Rect, ZoneFacts, RectHash> zones_;
  // The last zone asked for: an auction asks every robot about the same one in turn.
  std::pair<Rect, const ZoneFacts*> last_zone_{};
  std::vector<std::pair<Cell, int64_t>> last_to_base_;  // per base: last position asked, answer
};

}  // namespace roboclean
