#include "simulator_backend/botvac/botvac_body.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace roboclean::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSubstep = 0.01;  // seconds of physics per integration step

double cell_centre(int32_t i) {
  return (double(i) + 0.5) * kCellMm;
}

}  // namespace

BotvacBody::BotvacBody(const Grid& grid, Cell base, BodyConfig config)
    : grid_(grid), base_(base), config_(config), rng_(config.seed) {
  pose_ = Pose{cell_centre(base.x), cell_centre(base.y), 0.0};
  // Facing out of the base (it docks rear first).
  const Cell out = base_exit(grid, base);
  pose_.theta = std::atan2(double(out.y - base.y), double(out.x - base.x));
  home_ = pose_;
}

bool BotvacBody::on_base() const {
  return int32_t(std::floor(pose_.x / kCellMm)) == base_.x &&
         int32_t(std::floor(pose_.y / kCellMm)) == base_.y;
}

bool BotvacBody::blocked(double x, double y) const {
  const double r = config_.radius_mm;
  int32_t x0 = int32_t(std::floor((x - r) / kCellMm)), x1 = int32_t(std::floor((x + r) / kCellMm));
  int32_t y0 = int32_t(std::floor((y - r) / kCellMm)), y1 = int32_t(std::floor((y + r) / kCellMm));
  for (int32_t cy = y0; cy <= y1; ++cy) {
    for (int32_t cx = x0; cx <= x1; ++cx) {
      if (grid_.passable(Cell{cx, cy})) continue;
      // Nearest point of the cell's square to the centre.
      double nx = std::clamp(x, cx * kCellMm, (cx + 1) * kCellMm);
      double ny = std::clamp(y, cy * kCellMm, (cy + 1) * kCellMm);
      if (std::hypot(nx - x, ny - y) < r) return true;
    }
  }
  return false;
}

void BotvacBody::move(double left_mm, double right_mm, double speed) {
  speed = std::clamp(speed, 0.0, config_.max_speed);
  double longer = std::max(std::abs(left_mm), std::abs(right_mm));
  if (longer == 0.0 || speed == 0.0) return;  // ignored: the running move goes on
  left_left_ = left_mm;
  right_left_ = right_mm;
  left_speed_ = speed * std::abs(left_mm) / longer;
  right_speed_ = speed * std::abs(right_mm) / longer;
}

void BotvacBody::set_wheels_enabled(bool on) {
  wheels_enabled_ = on;
  if (!on) left_left_ = right_left_ = 0.0;
}

void BotvacBody::set_lifted(bool lifted) {
  lifted_ = lifted || fallen_;
  if (lifted_) left_left_ = right_left_ = 0.0;
}

void BotvacBody::set_drop(Cell cell, double depth_mm) {
  if (depth_mm > 0)
    drops_[{cell.x, cell.y}] = depth_mm;
  else
    drops_.erase({cell.x, cell.y});
}

double BotvacBody::depth_at(double x, double y) const {
  auto it = drops_.find({int32_t(std::floor(x / kCellMm)), int32_t(std::floor(y / kCellMm))});
  return it == drops_.end() ? 0.0 : it->second;
}

std::pair<double, double> BotvacBody::body_point(const Pose& p, double ahead_mm,
                                                 double side_mm) const {
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  return {p.x + ahead_mm * c - side_mm * s, p.y + ahead_mm * s + side_mm * c};
}

bool BotvacBody::wheel_over_drop(const Pose& p) {
  if (drops_.empty()) return false;
  bool over = false;
  for (double side : {config_.wheel_base_mm / 2, -config_.wheel_base_mm / 2}) {
    auto [x, y] = body_point(p, 0.0, side);
    over = over || depth_at(x, y) > 0;
    for (const auto& [cell, depth] : drops_) {
      const double nx = std::clamp(x, cell.first * kCellMm, (cell.first + 1) * kCellMm);
      const double ny = std::clamp(y, cell.second * kCellMm, (cell.second + 1) * kCellMm);
      closest_to_drop_ = std::min(closest_to_drop_, std::hypot(nx - x, ny - y));
    }
  }
  return over;
}

BotvacBody::DropReadings BotvacBody::drop_readings() const {
  auto read = [&](double side) {
    auto [x, y] = body_point(pose_, config_.drop_ahead_mm, side);
    const double d = config_.drop_floor_mm + depth_at(x, y);
    return int32_t(std::lround(std::min(d, config_.drop_max_mm)));
  };
  return {read(config_.drop_side_mm), read(-config_.drop_side_mm)};
}

void BotvacBody::step(double dt) {
  if (!moving() || lifted_ || !wheels_enabled_) return;
  auto part = [dt](double left, double speed) {
    double d = std::min(std::abs(left), speed * dt);
    return left < 0 ? -d : d;
  };
  double dl = part(left_left_, left_speed_), dr = part(right_left_, right_speed_);
  auto pose_after = [&](double f) {
    double ds = f * (dl + dr) / 2.0, dtheta = f * (dr - dl) / config_.wheel_base_mm;
    double mid = pose_.theta + dtheta / 2.0;
    return Pose{pose_.x + ds * std::cos(mid), pose_.y + ds * std::sin(mid),
                std::remainder(pose_.theta + dtheta, 2 * kPi)};
  };
  double done = 1.0;
  Pose next = pose_after(1.0);
  bool bumped = (dl + dr) != 0.0 && blocked(next.x, next.y);
  if (bumped) {
    // A glancing touch: the bumper gives and the disc slides along the wall (in TestMode
    // nothing stops the wheels), the odometry counting the whole wheel travel.
    Pose along_x{next.x, pose_.y, next.theta}, along_y{pose_.x, next.y, next.theta};
    const double gx = std::abs(next.x - pose_.x), gy = std::abs(next.y - pose_.y);
    const bool x_free = gx > 0.2 * (gx + gy) && !blocked(along_x.x, along_x.y);
    const bool y_free = gy > 0.2 * (gx + gy) && !blocked(along_y.x, along_y.y);
    if (x_free || y_free) {
      next = x_free && (!y_free || gx >= gy) ? along_x : along_y;
      bumped = false;
    } else if (gx + gy > 0) {
      // Grazing a corner: the bumper pushes the disc a few millimetres aside.
      const double ux = (next.x - pose_.x) / (gx + gy), uy = (next.y - pose_.y) / (gx + gy);
      for (double k : {2.0, 4.0, 8.0}) {
        for (double side : {1.0, -1.0}) {
          Pose aside{next.x - side * k * uy, next.y + side * k * ux, next.theta};
          if (!bumped || blocked(aside.x, aside.y)) continue;
          next = aside;
          bumped = false;
        }
      }
    }
  }
  if (bumped) {
    // As far as the disc goes before it touches, then the move ends with the bumper pressed.
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 12; ++i) {
      double mid = (lo + hi) / 2;
      Pose p = pose_after(mid);
      (blocked(p.x, p.y) ? hi : lo) = mid;
    }
    done = lo;
    next = pose_after(lo);
  }
  pose_ = next;
  if (wheel_over_drop(pose_)) {
    // Over the edge: the wheel drops, the robot is stuck there until someone lifts it out.
    fallen_ = lifted_ = true;
    left_left_ = right_left_ = 0.0;
    return;
  }
  std::normal_distribution<double> slip(1.0, config_.slip);
  left_odometry_ += done * dl * slip(rng_);
  right_odometry_ += done * dr * slip(rng_);
  left_left_ = bumped ? 0.0 : left_left_ - dl;
  right_left_ = bumped ? 0.0 : right_left_ - dr;
}

void BotvacBody::advance(Duration dt) {
  double left_s = double(dt.count()) / 1000.0;
  while (left_s > 0) {
    double h = std::min(left_s, kSubstep);
    bool working = moving() || brush_rpm_ > 0 || vacuum_percent_ > 0;
    step(h);
    double drain = config_.drain_idle + (working ? config_.drain_driving : 0.0);
    charge_ -= drain * h;
    if (on_base()) charge_ += config_.charge_rate * h;
    charge_ = std::clamp(charge_, 0.0, 100.0);
    left_s -= h;
  }
}

BotvacBody::Bumpers BotvacBody::bumpers() const {
  Bumpers b;
  const double reach = config_.radius_mm + 2.0;  // touching, not merely near
  for (int deg = -90; deg <= 90; deg += 10) {
    double a = pose_.theta + deg * kPi / 180.0;
    Cell c{int32_t(std::floor((pose_.x + reach * std::cos(a)) / kCellMm)),
           int32_t(std::floor((pose_.y + reach * std::sin(a)) / kCellMm))};
    if (grid_.passable(c)) continue;
    // A head-on touch presses the front plate's both switches.
    if (deg >= 30) b.left_side = true;
    if (deg >= 0 && deg < 30) b.left_front = true;
    if (deg <= 0 && deg > -30) b.right_front = true;
    if (deg <= -30) b.right_side = true;
  }
  return b;
}

// Walks the cells the ray crosses (Amanatides and Woo) to the first one that stops it.
double BotvacBody::ray(double angle) const {
  double ox = pose_.x - config_.lds_offset_mm * std::cos(pose_.theta);
  double oy = pose_.y - config_.lds_offset_mm * std::sin(pose_.theta);
  double dx = std::cos(angle), dy = std::sin(angle);
  int32_t cx = int32_t(std::floor(ox / kCellMm)), cy = int32_t(std::floor(oy / kCellMm));
  int32_t sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  auto first = [](double o, double d, int32_t c, int32_t s) -> double {
    if (d == 0) return INFINITY;
    double edge = (s > 0 ? c + 1 : c) * kCellMm;
    return (edge - o) / d;
  };
  double tx = first(ox, dx, cx, sx), ty = first(oy, dy, cy, sy);
  double step_x = dx == 0 ? double(INFINITY) : kCellMm / std::abs(dx);
  double step_y = dy == 0 ? double(INFINITY) : kCellMm / std::abs(dy);
  double t = 0;
  while (t < config_.lds_max_mm) {
    if (!grid_.passable(Cell{cx, cy})) return t;
    if (tx < ty) {
      t = tx;
      tx += step_x;
      cx += sx;
    } else {
      t = ty;
      ty += step_y;
      cy += sy;
    }
  }
  return config_.lds_max_mm;
}

std::array<LaserReading, 360> BotvacBody::scan() {
  std::array<LaserReading, 360> out{};
  if (!lds_rotating_) return out;
  std::uniform_real_distribution<double> chance(0.0, 1.0);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int a = 0; a < 360; ++a) {
    double d = ray(pose_.theta + a * kPi / 180.0);
    LaserReading& r = out[size_t(a)];
    if (d >= config_.lds_max_mm || chance(rng_) < config_.lds_dropout) {
      r.error = 0x8035;
      continue;
    }
    d = std::max(20.0, d + unit(rng_) * (config_.lds_noise_mm + 0.01 * d));
    r.distance_mm = int32_t(std::lround(d));
    r.intensity =
        int32_t(std::clamp(1400.0 * std::exp(-d / 3000.0) + 30.0 * unit(rng_), 10.0, 1400.0));
    if (chance(rng_) < config_.lds_strength_flag) {
      r.distance_mm += 16384;
      r.intensity = 12;
    }
  }
  return out;
}

}  // namespace roboclean::sim
