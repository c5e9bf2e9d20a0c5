#include "neato_serial/zone_run.hpp"

#include <fmt/format.h>

#include <cmath>

#include "agents/zone.hpp"

namespace roboclean::neato_serial {
namespace {

constexpr int kReplans = 6;

double cell_centre_mm(int32_t i) {
  return (i + 0.5) * kCellMm;
}

}  // namespace

Navigator::Navigator(Driver& driver, const Grid& grid)
    : driver_(driver),
      grid_(grid),
      routes_(grid),
      blocked_(size_t(grid.width()) * size_t(grid.height()), 0) {
  routes_.set_blocked(&blocked_);
}

void Navigator::block(Cell c, RunReport& report) {
  if (!grid_.contains(c) || blocked_[index(c)] != 0) return;
  blocked_[index(c)] = 1;
  report.skipped.push_back(c);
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
      auto a = driver_.go_to(cell_centre_mm(c.x), cell_centre_mm(c.y), check);
      if (!a) return std::unexpected(a.error());
      if (*a == Arrival::Arrived) continue;
      if (*a != Arrival::Blocked) {
        report.end = *a;
        report.why = fmt::format("{} on the way to cell ({}, {})", to_string(*a), c.x, c.y);
        return report;
      }
      block(c, report);
      if (c == target) {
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
      if (leg.end != Arrival::Arrived && leg.end != Arrival::Blocked) {
        leg.skipped = report.skipped;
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
