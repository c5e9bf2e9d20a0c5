#include "neato_serial/localizer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace roboclean::neato_serial {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kClearanceCap = 2 * kCellMm;

int32_t cell_of(double mm) {
  return int32_t(std::floor(mm / kCellMm));
}

}  // namespace

Localizer::Localizer(const Grid& grid, LocalizerConfig config)
    : grid_(grid), config_(config), rng_(config.seed) {}

void Localizer::start(Pose2 start, double spread_mm, double spread_rad) {
  std::normal_distribution<double> xy(0.0, spread_mm), turn(0.0, spread_rad);
  particles_.assign(size_t(std::max(1, config_.particles)), Particle{});
  for (Particle& p : particles_) {
    p.pose = Pose2{start.x + xy(rng_), start.y + xy(rng_), start.theta + turn(rng_)};
  }
  misfits_ = 0;
  fit_ = 1.0;
  update_estimate();
}

void Localizer::moved(double left_mm, double right_mm) {
  std::normal_distribution<double> unit(0.0, 1.0);
  for (Particle& p : particles_) {
    auto noisy = [&](double d) {
      return d + unit(rng_) * (config_.odometry_noise * std::abs(d) + config_.odometry_floor_mm);
    };
    double l = noisy(left_mm), r = noisy(right_mm);
    double ds = (l + r) / 2.0, dtheta = (r - l) / config_.wheel_base_mm;
    double mid = p.pose.theta + dtheta / 2.0;
    p.pose.x += ds * std::cos(mid);
    p.pose.y += ds * std::sin(mid);
    p.pose.theta = std::remainder(p.pose.theta + dtheta, 2 * kPi);
  }
  update_estimate();
}

bool Localizer::inside_obstacle(double x, double y) const {
  return !grid_.passable(Cell{cell_of(x), cell_of(y)});
}

double Localizer::clearance(double x, double y) const {
  if (inside_obstacle(x, y)) return 0.0;
  double best = kClearanceCap;
  const int32_t cx = cell_of(x), cy = cell_of(y);
  for (int32_t ny = cy - 2; ny <= cy + 2; ++ny) {
    for (int32_t nx = cx - 2; nx <= cx + 2; ++nx) {
      if (grid_.passable(Cell{nx, ny})) continue;
      double px = std::clamp(x, nx * kCellMm, (nx + 1) * kCellMm);
      double py = std::clamp(y, ny * kCellMm, (ny + 1) * kCellMm);
      best = std::min(best, std::hypot(px - x, py - y));
    }
  }
  return best;
}

void Localizer::scanned(const Ranges& ranges) {
  if (particles_.empty()) return;
  const double two_sigma2 = 2 * config_.hit_sigma_mm * config_.hit_sigma_mm;
  const double hit = 1.0 - config_.random_share;
  std::vector<double> log_weights(particles_.size());
  for (size_t i = 0; i < particles_.size(); ++i) {
    const Pose2& p = particles_[i].pose;
    if (inside_obstacle(p.x, p.y)) {
      log_weights[i] = -INFINITY;  // a robot cannot stand in a wall
      continue;
    }
    double ox = p.x - config_.lds_offset_mm * std::cos(p.theta);
    double oy = p.y - config_.lds_offset_mm * std::sin(p.theta);
    double sum = 0;
    for (int a = 0; a < 360; a += config_.beam_stride) {
      int32_t r = ranges[size_t(a)];
      if (r <= 0 || r > config_.max_range_mm) continue;
      double angle = p.theta + a * kPi / 180.0;
      double d = clearance(ox + r * std::cos(angle), oy + r * std::sin(angle));
      sum += std::log(hit * std::exp(-d * d / two_sigma2) + config_.random_share);
    }
    log_weights[i] = sum;
  }
  double top = *std::max_element(log_weights.begin(), log_weights.end());
  if (!std::isfinite(top)) {
    misfits_ = config_.lost_after;  // every particle in a wall: nothing to go on
    return;
  }
  for (size_t i = 0; i < particles_.size(); ++i) {
    particles_[i].weight *= std::exp(log_weights[i] - top);
  }
  update_estimate();
  resample();

  // How well the scan fits the map at the estimate: beams that end near a wall.
  double ox = estimate_.x - config_.lds_offset_mm * std::cos(estimate_.theta);
  double oy = estimate_.y - config_.lds_offset_mm * std::sin(estimate_.theta);
  int used = 0, near = 0;
  for (int a = 0; a < 360; a += config_.beam_stride) {
    int32_t r = ranges[size_t(a)];
    if (r <= 0 || r > config_.max_range_mm) continue;
    double angle = estimate_.theta + a * kPi / 180.0;
    ++used;
    near += clearance(ox + r * std::cos(angle), oy + r * std::sin(angle)) < 2 * config_.hit_sigma_mm
                ? 1
                : 0;
  }
  if (used > 0) fit_ = double(near) / double(used);
  misfits_ = used > 0 && fit_ < config_.lost_fit ? misfits_ + 1 : 0;
}

// Low-variance resampling, when the weights have gathered on a few particles.
void Localizer::resample() {
  double total = 0, squares = 0;
  for (const Particle& p : particles_) {
    total += p.weight;
    squares += p.weight * p.weight;
  }
  if (total <= 0) return;
  double effective = total * total / squares;
  if (effective > double(particles_.size()) / 2) return;
  std::vector<Particle> next;
  next.reserve(particles_.size());
  double step = total / double(particles_.size());
  double u = std::uniform_real_distribution<double>(0, step)(rng_), c = particles_[0].weight;
  size_t i = 0;
  for (size_t m = 0; m < particles_.size(); ++m) {
    double target = u + double(m) * step;
    while (target > c && i + 1 < particles_.size())
      c += particles_[++i].weight;
    next.push_back(Particle{particles_[i].pose, 1.0});
  }
  particles_ = std::move(next);
}

void Localizer::update_estimate() {
  double total = 0, x = 0, y = 0, s = 0, c = 0;
  for (const Particle& p : particles_) {
    total += p.weight;
    x += p.weight * p.pose.x;
    y += p.weight * p.pose.y;
    s += p.weight * std::sin(p.pose.theta);
    c += p.weight * std::cos(p.pose.theta);
  }
  if (total <= 0) return;
  estimate_ = Pose2{x / total, y / total, std::atan2(s, c)};
  double var = 0;
  for (const Particle& p : particles_) {
    double dx = p.pose.x - estimate_.x, dy = p.pose.y - estimate_.y;
    var += p.weight * (dx * dx + dy * dy);
  }
  spread_ = std::sqrt(var / total);
}

}  // namespace roboclean::neato_serial
