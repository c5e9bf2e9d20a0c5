#include "neato_serial/driver.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <thread>

namespace roboclean::neato_serial {
namespace {

double wrap(double a) {
  return std::remainder(a, 2 * std::numbers::pi);
}

}  // namespace

const char* to_string(Arrival a) {
  switch (a) {
    case Arrival::Arrived:
      return "arrived";
    case Arrival::Blocked:
      return "blocked";
    case Arrival::Held:
      return "held";
    case Arrival::Lifted:
      return "lifted";
    case Arrival::Lost:
      return "lost";
    case Arrival::Cliff:
      return "a drop ahead";
  }
  return "?";
}

Pose2 base_pose(const Grid& grid, Cell base) {
  const Cell out = base_exit(grid, base);
  return Pose2{(base.x + 0.5) * kCellMm, (base.y + 0.5) * kCellMm,
               std::atan2(double(out.y - base.y), double(out.x - base.x))};
}

Driver::Driver(Console& console, const Grid& grid, const Clock& clock, DriveSettings settings,
               LocalizerConfig localizer)
    : console_(console),
      grid_(grid),
      clock_(clock),
      settings_(settings),
      localizer_(grid, localizer),
      wheel_base_mm_(localizer.wheel_base_mm) {}

Cell Driver::cell() const {
  const Pose2 p = pose();
  return Cell{int32_t(std::floor(p.x / kCellMm)), int32_t(std::floor(p.y / kCellMm))};
}

Result<void> Driver::take_control(Pose2 start) {
  start_misfit_ = false;
  for (const char* c : {"TestMode On", "SetLDSRotation On"}) {
    auto r = console_.run(c);
    if (!r) return std::unexpected(r.error());
    if (!r->lines.empty()) return fail(Errc::Rejected, fmt::format("{}: {}", c, r->lines.front()));
  }
  in_control_ = true;
  cleaning_ = false;
  last_motors_.reset();
  if (auto r = read_odometry(); !r) return r;
  localizer_.start(start);
  // The turret takes a moment to reach speed: the first scans may have no ranges.
  const SteadyTime until = clock_.steady_now() + settings_.lds_spin_up;
  for (;;) {
    auto reply = console_.run("GetLDSScan");
    if (!reply) return std::unexpected(reply.error());
    auto lds = parse_lds_scan(*reply);
    if (!lds) return std::unexpected(lds.error());
    if (lds->valid_count() >= 90) {
      Ranges ranges{};
      for (size_t a = 0; a < ranges.size(); ++a)
        ranges[a] = lds->readings[a].valid() ? lds->readings[a].distance_mm : 0;
      localizer_.scanned(ranges);
      break;
    }
    if (clock_.steady_now() >= until)
      return fail(Errc::Rejected,
                  fmt::format("the laser scanner gave {} ranges of 360 after {} ms: is its "
                              "turret blocked?",
                              lds->valid_count(), settings_.lds_spin_up.count()));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  if (localizer_.fit() < settings_.start_fit) {
    start_misfit_ = true;
    return fail(Errc::Rejected,
                fmt::format("the first scan does not fit the map at cell ({}, {}) ({:.0f} % of "
                            "its beams near a wall)",
                            int32_t(start.x / kCellMm), int32_t(start.y / kCellMm),
                            100.0 * localizer_.fit()));
  }
  return {};
}

Result<void> Driver::release() {
  if (!in_control_) return {};
  Result<void> first_error;
  for (const char* c :
       {"SetMotor LWheelDisable RWheelDisable", "SetMotor LWheelEnable RWheelEnable",
        "SetMotor BrushDisable", "SetMotor VacuumOff", "SetLDSRotation Off", "TestMode Off"}) {
    auto r = console_.run(c);
    if (!r && first_error) first_error = std::unexpected(r.error());
  }
  if (first_error) {
    in_control_ = false;
    cleaning_ = false;
  }
  return first_error;
}

Result<void> Driver::set_cleaning(bool on) {
  const std::string commands[] = {
      on ? "SetMotor BrushEnable" : "SetMotor BrushDisable",
      on ? fmt::format("SetMotor Brush RPM {}", settings_.brush_rpm) : "SetMotor VacuumOff",
      on ? fmt::format("SetMotor VacuumOn VacuumSpeed {}", settings_.vacuum_percent) : ""};
  for (const std::string& c : commands) {
    if (c.empty()) continue;
    auto r = console_.run(c);
    if (!r) return std::unexpected(r.error());
    if (!r->lines.empty()) return fail(Errc::Rejected, fmt::format("{}: {}", c, r->lines.front()));
  }
  cleaning_ = on;
  return {};
}

Result<void> Driver::stop_wheels() {
  for (const char* c :
       {"SetMotor LWheelDisable RWheelDisable", "SetMotor LWheelEnable RWheelEnable"}) {
    auto r = console_.run(c);
    if (!r) return std::unexpected(r.error());
  }
  return {};
}

Result<void> Driver::read_odometry() {
  auto reply = console_.run("GetMotors");
  if (!reply) return std::unexpected(reply.error());
  auto m = parse_motors(*reply);
  if (!m) return std::unexpected(m.error());
  if (last_motors_)
    localizer_.moved(double(m->left_mm - last_motors_->left_mm),
                     double(m->right_mm - last_motors_->right_mm));
  last_motors_ = *m;
  return {};
}

// The drop sensors first: of what is read here, a drop ahead leaves the least time.
Result<void> Driver::read_sensors() {
  auto analog = console_.run("GetAnalogSensors");
  if (!analog) return std::unexpected(analog.error());
  auto a = parse_analog_sensors(*analog);
  if (!a) return std::unexpected(a.error());
  drops_ = *a;
  auto reply = console_.run("GetDigitalSensors");
  if (!reply) return std::unexpected(reply.error());
  auto d = parse_digital_sensors(*reply);
  if (!d) return std::unexpected(d.error());
  sensors_ = *d;
  return {};
}

bool Driver::drop_seen() const {
  return drops_ &&
         (drops_->drop_left_mm > settings_.cliff_mm || drops_->drop_right_mm > settings_.cliff_mm);
}

// The cell a drop sensor that fired looks at, on the pose read after the stop: the edge came
// into view moments before, so a point a little past the sensor is in the drop.
void Driver::note_drop_cell() {
  const Pose2 p = pose();
  const bool left = drops_->drop_left_mm > settings_.cliff_mm;
  const double ahead = settings_.drop_ahead_mm + 40.0;
  const double side = left ? settings_.drop_side_mm : -settings_.drop_side_mm;
  const double x = p.x + ahead * std::cos(p.theta) - side * std::sin(p.theta);
  const double y = p.y + ahead * std::sin(p.theta) + side * std::cos(p.theta);
  drop_cell_ = Cell{int32_t(std::floor(x / kCellMm)), int32_t(std::floor(y / kCellMm))};
}

Result<void> Driver::scan() {
  auto reply = console_.run("GetLDSScan");
  if (!reply) return std::unexpected(reply.error());
  auto lds = parse_lds_scan(*reply);
  if (!lds) return std::unexpected(lds.error());
  Ranges ranges{};
  for (size_t a = 0; a < ranges.size(); ++a)
    ranges[a] = lds->readings[a].valid() ? lds->readings[a].distance_mm : 0;
  // A scan with few ranges (the turret slowing, most beams flagged) tells too little.
  if (lds->valid_count() >= 60) localizer_.scanned(ranges);
  return {};
}

// Waits, the wheels stopped and the cleaning motors off, until the caller says go on or quit.
Result<void> Driver::hold(const Check& check) {
  if (auto r = stop_wheels(); !r) return r;
  const bool was_cleaning = cleaning_;
  if (was_cleaning) {
    if (auto r = set_cleaning(false); !r) return r;
  }
  Go go = check();
  while (go == Go::Hold) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    go = check();
  }
  if (go == Go::On && was_cleaning) return set_cleaning(true);
  return {};
}

// One wheel move, followed until it ends: the odometry into the localiser, the bumpers and wheel
// drop checked at every poll, and the drop sensors while it goes forward (they look ahead: a
// turn on the spot or a back-off takes no wheel towards what they see).
Result<Driver::MoveEnd> Driver::run_move(double left_mm, double right_mm, double speed,
                                         const Check& check) {
  MoveEnd end;
  const bool forward = left_mm > 0 && right_mm > 0;
  if (auto r = read_odometry(); !r) return std::unexpected(r.error());
  const MotorState from = *last_motors_;
  const std::string command =
      fmt::format("SetMotor LWheelDist {} RWheelDist {} Speed {}", std::lround(left_mm),
                  std::lround(right_mm), std::lround(speed));
  auto sent = console_.run(command);
  if (!sent) return std::unexpected(sent.error());
  if (!sent->lines.empty())
    return fail(Errc::Rejected, fmt::format("{}: {}", command, sent->lines.front()));
  ++moves_;
  const SteadyTime deadline = clock_.steady_now() + settings_.move_timeout;
  std::optional<MotorState> before;
  for (int still = 0;;) {
    std::this_thread::sleep_for(settings_.poll);
    // The sensors first, and a drop or a lift stops the wheels before anything else is read.
    if (auto r = read_sensors(); !r) return std::unexpected(r.error());
    end.lifted = sensors_->left_wheel_dropped || sensors_->right_wheel_dropped;
    end.cliff = !end.lifted && forward && drop_seen();
    if (end.lifted || end.cliff) break;
    if (auto r = read_odometry(); !r) return std::unexpected(r.error());
    const MotorState& now = *last_motors_;
    if (check() != Go::On) {
      end.held = true;
      break;
    }
    const double dl = double(now.left_mm - from.left_mm), dr = double(now.right_mm - from.right_mm);
    if (std::abs(dl - left_mm) <= 3.0 && std::abs(dr - right_mm) <= 3.0) break;
    const bool progress =
        !before || now.left_mm != before->left_mm || now.right_mm != before->right_mm;
    before = now;
    still = progress ? 0 : still + 1;
    if (still >= 2) {
      // The move ended short of its length: against something, if a bumper says so.
      end.bumped = sensors_->bumped;
      break;
    }
    if (clock_.steady_now() >= deadline) {
      if (auto r = stop_wheels(); !r) return std::unexpected(r.error());
      return fail(Errc::Timeout, fmt::format("a wheel move did not end within {} ms: stopped",
                                             settings_.move_timeout.count()));
    }
  }
  if (end.lifted || end.held || end.cliff) {
    if (auto r = stop_wheels(); !r) return std::unexpected(r.error());
  }
  if (end.lifted || end.cliff) {
    if (auto r = read_odometry(); !r) return std::unexpected(r.error());
  }
  if (end.cliff) note_drop_cell();
  if (end.bumped) ++bumps_;
  return end;
}

Result<Arrival> Driver::turn_to(double theta, const Check& check) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    const double error = wrap(theta - pose().theta);
    if (std::abs(error) <= settings_.heading_tolerance) return Arrival::Arrived;
    const double wheel = error * wheel_base_mm_ / 2.0;
    auto end = run_move(-wheel, wheel, settings_.turn_speed_mm_s, check);
    if (!end) return std::unexpected(end.error());
    if (end->lifted) return Arrival::Lifted;
    if (end->held) {
      if (auto h = hold(check); !h) return std::unexpected(h.error());
      if (check() == Go::Quit) return Arrival::Held;
    }
  }
  return Arrival::Arrived;
}

Result<Arrival> Driver::go_to(double x, double y, const Check& check) {
  for (int attempt = 0; attempt < 8; ++attempt) {
    const Pose2 p = pose();
    const double dist = std::hypot(x - p.x, y - p.y);
    if (dist <= settings_.arrive_mm) return Arrival::Arrived;
    auto turned = turn_to(std::atan2(y - p.y, x - p.x), check);
    if (!turned || *turned != Arrival::Arrived) return turned;
    const double ahead = std::min(dist, settings_.max_move_mm);
    auto end = run_move(ahead, ahead, settings_.speed_mm_s, check);
    if (!end) return std::unexpected(end.error());
    if (end->lifted) return Arrival::Lifted;
    if (end->held) {
      if (auto h = hold(check); !h) return std::unexpected(h.error());
      if (check() == Go::Quit) return Arrival::Held;
      continue;
    }
    if (end->cliff) {
      auto back = run_move(-settings_.drop_back_off_mm, -settings_.drop_back_off_mm,
                           settings_.speed_mm_s, check);
      if (!back) return std::unexpected(back.error());
      return back->lifted ? Arrival::Lifted : Arrival::Cliff;
    }
    if (auto s = scan(); !s) return std::unexpected(s.error());
    if (lost()) {
      if (auto r = stop_wheels(); !r) return std::unexpected(r.error());
      return Arrival::Lost;
    }
    if (end->bumped) {
      // Touching a wall beside the point is being there: the cells are barely wider than the
      // robot.
      if (std::hypot(x - pose().x, y - pose().y) <= 150.0) return Arrival::Arrived;
      auto back =
          run_move(-settings_.back_off_mm, -settings_.back_off_mm, settings_.speed_mm_s, check);
      if (!back) return std::unexpected(back.error());
      return Arrival::Blocked;
    }
  }
  return std::hypot(x - pose().x, y - pose().y) <= 2 * settings_.arrive_mm ? Arrival::Arrived
                                                                           : Arrival::Blocked;
}

}  // namespace roboclean::neato_serial
