#include "valetudo_client/calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace roboclean::valetudo {
namespace {

// Solves the 3x3 system a * x = b by Gaussian elimination with partial pivoting.
bool solve3(std::array<std::array<double, 4>, 3> a, std::array<double, 3>& x) {
  for (size_t col = 0; col < 3; ++col) {
    size_t pivot = col;
    for (size_t r = col + 1; r < 3; ++r)
      if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
    if (std::abs(a[pivot][col]) < 1e-9) return false;
    std::swap(a[col], a[pivot]);
    for (size_t r = 0; r < 3; ++r) {
      if (r == col) continue;
      const double f = a[r][col] / a[col][col];
      for (size_t k = col; k < 4; ++k)
        a[r][k] -= f * a[col][k];
    }
  }
  for (size_t i = 0; i < 3; ++i)
    x[i] = a[i][3] / a[i][i];
  return true;
}

}  // namespace

Result<Calibration> Calibration::fit(const std::vector<CalibrationPoint>& points) {
  if (points.size() < 3)
    return fail(Errc::Invalid,
                fmt::format("calibration needs three or more points, got {}", points.size()));
  // Normal equations of the least-squares fit, one per robot axis; grid points centred first
  // so that the sums stay well conditioned.
  double mx = 0, my = 0;
  for (const auto& p : points) {
    mx += p.cell.x + 0.5;
    my += p.cell.y + 0.5;
  }
  mx /= double(points.size());
  my /= double(points.size());
  std::array<std::array<double, 4>, 3> ax{}, ay{};
  for (const auto& p : points) {
    const std::array<double, 3> g = {p.cell.x + 0.5 - mx, p.cell.y + 0.5 - my, 1.0};
    for (size_t i = 0; i < 3; ++i) {
      for (size_t j = 0; j < 3; ++j)
        ax[i][j] += g[i] * g[j];
      ax[i][3] += g[i] * p.robot.x;
      ay[i][3] += g[i] * p.robot.y;
    }
  }
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = 0; j < 3; ++j)
      ay[i][j] = ax[i][j];
  std::array<double, 3> sx{}, sy{};
  if (!solve3(ax, sx) || !solve3(ay, sy))
    return fail(Errc::Invalid, "calibration points lie on one line: give three that do not");
  Calibration c;
  // Undo the centring: robot = s0 * (gx - mx) + s1 * (gy - my) + s2.
  c.m_ = {sx[0], sx[1], sx[2] - sx[0] * mx - sx[1] * my,
          sy[0], sy[1], sy[2] - sy[0] * mx - sy[1] * my};
  const double det = c.m_[0] * c.m_[4] - c.m_[1] * c.m_[3];
  if (std::abs(det) < 1e-6) return fail(Errc::Invalid, "calibration maps the grid onto a line");
  c.points_ = points;
  return c;
}

RobotPoint Calibration::to_robot(double gx, double gy) const {
  return {m_[0] * gx + m_[1] * gy + m_[2], m_[3] * gx + m_[4] * gy + m_[5]};
}

std::array<double, 2> Calibration::to_grid(RobotPoint p) const {
  const double det = m_[0] * m_[4] - m_[1] * m_[3];
  const double dx = p.x - m_[2], dy = p.y - m_[5];
  return {(m_[4] * dx - m_[1] * dy) / det, (m_[0] * dy - m_[3] * dx) / det};
}

Cell Calibration::to_cell(RobotPoint p) const {
  const auto g = to_grid(p);
  auto clamp = [](double v) { return int32_t(std::clamp(std::floor(v), -1e9, 1e9)); };
  return {clamp(g[0]), clamp(g[1])};
}

std::vector<double> Calibration::residuals_in_cells() const {
  std::vector<double> out;
  for (const auto& p : points_) {
    const auto g = to_grid(p.robot);
    out.push_back(std::hypot(g[0] - (p.cell.x + 0.5), g[1] - (p.cell.y + 0.5)));
  }
  return out;
}

double Calibration::cell_size_cm() const {
  return std::sqrt(std::abs(m_[0] * m_[4] - m_[1] * m_[3]));
}

bool Calibration::axis_aligned(double tolerance) const {
  // The grid's x axis in the robot's frame; aligned when it points along one robot axis.
  const double angle = std::atan2(m_[3], m_[0]);
  const double quarter = std::numbers::pi / 2;
  const double off = std::abs(angle - quarter * std::round(angle / quarter));
  return off <= tolerance;
}

std::vector<RobotBox> Calibration::boxes_for(const Rect& zone, int32_t max_boxes) const {
  auto box_of = [&](double x0, double y0, double x1, double y1) {
    const RobotPoint c[4] = {to_robot(x0, y0), to_robot(x1, y0), to_robot(x1, y1),
                             to_robot(x0, y1)};
    double lx = c[0].x, hx = c[0].x, ly = c[0].y, hy = c[0].y;
    for (const auto& p : c) {
      lx = std::min(lx, p.x), hx = std::max(hx, p.x);
      ly = std::min(ly, p.y), hy = std::max(hy, p.y);
    }
    // Outward to whole cm, but not past a value that is whole up to rounding error.
    constexpr double kEps = 1e-6;
    return RobotBox{int64_t(std::floor(lx + kEps)), int64_t(std::floor(ly + kEps)),
                    int64_t(std::ceil(hx - kEps)), int64_t(std::ceil(hy - kEps))};
  };
  const int32_t w = zone.x1 - zone.x0, h = zone.y1 - zone.y0;
  if (w <= 0 || h <= 0) return {};
  const int32_t strips =
      axis_aligned() ? 1 : std::clamp(std::max(w, h), int32_t{1}, std::max(max_boxes, 1));
  std::vector<RobotBox> out;
  for (int32_t i = 0; i < strips; ++i) {
    if (w >= h) {
      const double a = zone.x0 + double(w) * i / strips, b = zone.x0 + double(w) * (i + 1) / strips;
      out.push_back(box_of(a, zone.y0, b, zone.y1));
    } else {
      const double a = zone.y0 + double(h) * i / strips, b = zone.y0 + double(h) * (i + 1) / strips;
      out.push_back(box_of(zone.x0, a, zone.x1, b));
    }
  }
  return out;
}

}  // namespace roboclean::valetudo
