#include "neato_serial/zone_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "agents/zone.hpp"

namespace roboclean::neato_serial {
namespace {

constexpr int kReplans = 6;
constexpr double kDropClearanceMm = 50.0;

double cell_centre_mm(int32_t i) {
  return (i + 0.5) * kCellMm;
}

}  // namespace

Navigator::Navigator(Driver& driver, const Grid& grid)
    : driver_(driver),
      grid_(grid),
      routes_(grid),
      blocked_(size_t(grid.width()) * size_t(grid.height()), 0),
      drops_(blocked_.size(), 0) {
  routes_.set_blocked(&blocked_);
}

bool Navigator::block(Cell c, RunReport& report) {
  if (!grid_.contains(c) || blocked_[index(c)] != 0) return false;
  blocked_[index(c)] = 1;
  report.skipped.push_back(c);
  return true;
}

std::pair<double, double> Navigator::waypoint(Cell c) const {
  double dx = 0, dy = 0;
  for (int32_t oy = -1; oy <= 1; ++oy)
    for (int32_t ox = -1; ox <= 1; ++ox) {
      const Cell n{c.x + ox, c.y + oy};
      if ((ox != 0 || oy != 0) && grid_.contains(n) && drops_[index(n)] != 0) {
        dx -= ox;
        dy -= oy;
      }
    }
  auto shift = [](double d) { return std::clamp(d, -1.0, 1.0) * kDropClearanceMm; };
  return {cell_centre_mm(c.x) + shift(dx), cell_centre_mm(c.y) + shift(dy)};
}

// Cell by cell; a cell that blocks the way is marked and the route planned again around it.
Result<RunReport> Navigator::follow(Cell target, const Driver::Check& check, RunReport& report) {
  for (int plan = 0; plan <= kReplans; ++plan) {
    auto route = routes_.route(driver_.cell(), target);
    if (!route) {
      report.end = Arrival::Blocked;
      report.why = fmt::format("no way from cell ({}, {}) to ({}, {})", driver_.cell().x,
                               driver_.cell().y, target.x, target.y);
      return report;
    }
    if (route->empty()) route->push_back(target);  // in the cell: to its centre
    bool replan = false;
    for (const Cell& c : *route) {
      const auto [x, y] = waypoint(c);
      auto a = driver_.go_to(x, y, check);
      if (!a) return std::unexpected(a.error());
      if (*a == Arrival::Arrived) continue;
      if (*a != Arrival::Blocked && *a != Arrival::Cliff) {
        report.end = *a;
        report.why = fmt::format("{} on the way to cell ({}, {})", to_string(*a), c.x, c.y);
        return report;
      }
      // A drop is where the sensor saw it, which need not be the cell driven to; one seen
      // again where it is already known blocks the cell driven to instead.
      const Cell drop = *a == Arrival::Cliff ? driver_.drop_cell().value_or(c) : c;
      if (*a == Arrival::Cliff && block(drop, report)) {
        report.drops.push_back(drop);
        drops_[index(drop)] = 1;
      } else
        block(c, report);
      if (c == target && blocked_[index(c)] != 0) {
        report.end = Arrival::Blocked;
        report.why = fmt::format("cell ({}, {}) is blocked", c.x, c.y);
        return report;
      }
      replan = true;
      break;
    }
    if (!replan) {
      report.end = Arrival::Arrived;
      return report;
    }
  }
  report.end = Arrival::Blocked;
  report.why =
      fmt::format("cell ({}, {}) not reached after {} detours", target.x, target.y, kReplans);
  return report;
}

Result<RunReport> Navigator::drive_to(Cell target, const Driver::Check& check) {
  RunReport report;
  return follow(target, check, report);
}

Result<RunReport> Navigator::sweep(const Rect& rect, int32_t from, const Driver::Check& check,
                                   const std::function<void(int32_t)>& swept) {
  RunReport report;
  const std::vector<Cell> cells = sweep_order(grid_, rect);
  for (size_t i = size_t(std::max(from, 0)); i < cells.size(); ++i) {
    const Cell c = cells[i];
    if (blocked_[index(c)] == 0) {
      RunReport leg;
      auto r = follow(c, check, leg);
      if (!r) return r;
      report.skipped.insert(report.skipped.end(), leg.skipped.begin(), leg.skipped.end());
      report.drops.insert(report.drops.end(), leg.drops.begin(), leg.drops.end());
      if (leg.end != Arrival::Arrived && leg.end != Arrival::Blocked) {
        leg.skipped = report.skipped;
        leg.drops = report.drops;
        return leg;
      }
      // The first cell reached: the brush and the vacuum on for the rest of the sweep.
      if (leg.end == Arrival::Arrived && !driver_.cleaning()) {
        if (auto on = driver_.set_cleaning(true); !on) return std::unexpected(on.error());
      }
    }
    swept(int32_t(i + 1));
  }
  if (driver_.cleaning()) {
    if (auto off = driver_.set_cleaning(false); !off) return std::unexpected(off.error());
  }
  report.end = Arrival::Arrived;
  return report;
}

}  // namespace roboclean::neato_serial
