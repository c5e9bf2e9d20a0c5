#include "daemon/scenario/localisation_run.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace roboclean::scenario {
namespace {

constexpr double kPi = std::numbers::pi;

neato_serial::Ranges ranges_of(const std::array<sim::LaserReading, 360>& scan) {
  neato_serial::Ranges out{};
  for (size_t a = 0; a < scan.size(); ++a) {
    const sim::LaserReading& r = scan[a];
    out[a] = r.error == 0 && r.distance_mm < 16384 ? r.distance_mm : 0;
  }
  return out;
}

}  // namespace

LocalisationResult run_localisation(const FactoryMap& map, const LocalisationOptions& o) {
  sim::BodyConfig body_config = o.body;
  body_config.seed = o.seed;
  sim::BotvacBody body(map.grid, map.grid.bases()[size_t(o.robot - 1)], body_config);
  body.set_lds_rotating(true);
  neato_serial::LocalizerConfig lc = o.localizer;
  lc.seed = o.seed * 7919 + 1;
  neato_serial::Localizer localizer(map.grid, lc);
  const sim::Pose& p0 = body.pose();
  localizer.start({p0.x + o.start_offset_mm, p0.y, p0.theta});

  std::mt19937_64 rng(o.seed);
  LocalisationResult result;
  int64_t last_left = body.left_position_mm(), last_right = body.right_position_mm();
  Duration since_scan{0};
  int32_t scans = 0;
  auto tick = [&] {
    body.advance(o.odometry_period);
    int64_t l = body.left_position_mm(), r = body.right_position_mm();
    localizer.moved(double(l - last_left), double(r - last_right));
    result.driven_mm += std::abs((l - last_left) + (r - last_right)) / 2;
    last_left = l;
    last_right = r;
    since_scan += o.odometry_period;
    if (since_scan < o.scan_period) return;
    since_scan = Duration(0);
    neato_serial::Ranges ranges = ranges_of(body.scan());
    if (o.before_scan) o.before_scan(scans, body, ranges);
    localizer.scanned(ranges);
    ++scans;
    const neato_serial::Pose2 e = localizer.pose();
    result.errors_mm.push_back(std::hypot(e.x - body.pose().x, e.y - body.pose().y));
    result.lost.push_back(localizer.lost());
    result.fit.push_back(localizer.fit());
  };
  auto run_move = [&](double left, double right, double speed) {
    body.move(left, right, speed);
    for (int guard = 0; body.moving() && guard < 400; ++guard)
      tick();
  };
  std::uniform_real_distribution<double> turn(-2.0, 2.0);
  for (int32_t leg = 0; leg < o.legs; ++leg) {
    // Turn by up to 115 degrees, then drive towards what the scanner says is open, keeping
    // 40 cm off the wall.
    double angle = turn(rng);
    double wheel = angle * body_config.wheel_base_mm / 2.0;
    run_move(-wheel, wheel, 150);
    double ahead = body.ray(body.pose().theta) - body_config.lds_offset_mm - 400.0;
    if (ahead > 100) run_move(std::min(ahead, 2500.0), std::min(ahead, 2500.0), 250);
  }
  return result;
}

FactoryMap rack_hall(int32_t side) {
  std::vector<CellKind> cells(size_t(side) * size_t(side), CellKind::Empty);
  auto set = [&](int32_t x, int32_t y, CellKind k) {
    cells[size_t(y) * size_t(side) + size_t(x)] = k;
  };
  for (int32_t i = 0; i < side; ++i) {
    set(i, 0, CellKind::Obstacle);
    set(i, side - 1, CellKind::Obstacle);
    set(0, i, CellKind::Obstacle);
    set(side - 1, i, CellKind::Obstacle);
  }
  for (int32_t x = 10; x + 1 < side - 6; x += 14) {
    for (int32_t y = 8; y < side - 8; ++y) {
      if ((y - 8) % 30 >= 24) continue;  // a cross aisle
      set(x, y, CellKind::Obstacle);
      set(x + 1, y, CellKind::Obstacle);
    }
  }
  set(2, 2, CellKind::Base);
  FactoryMap map;
  map.grid = Grid(side, side, std::move(cells));
  map.robot_count = 1;
  return map;
}

}  // namespace roboclean::scenario
