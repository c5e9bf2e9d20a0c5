// The physics of one emulated Botvac on the factory grid: a disc on two wheels driven by
// relative wheel moves, its bumpers, wheel drop, drop (cliff) sensors, battery and charge base,
// and its laser scanner, ray cast on the map. What the serial console reads and drives
// (botvac_console).
//
// The floor frame: x along the map's columns, y along its rows, in millimetres from the
// map's corner; a cell is kCellMm (agents/grid.hpp). Headings are from +x towards +y, which is
// counter-clockwise in this frame (the scanner's and the wheels' sense: positive turns left).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>

#include "agents/grid.hpp"
#include "base/time.hpp"

namespace roboclean::sim {

struct BodyConfig {
  double wheel_base_mm = 248.0;
  double radius_mm = 160.0;          // a D7 is about 32 cm across: it fits a cell
  double lds_offset_mm = 92.5;       // the scanner sits this far behind the wheel axle
  double max_speed = 350.0;          // mm/s, as the D series accepts
  double slip = 0.01;                // odometry error per wheel, a fraction of the distance (sigma)
  double lds_noise_mm = 10.0;        // range noise (sigma), plus 1 % of the range
  double lds_max_mm = 6000.0;        // no return beyond
  double lds_dropout = 0.02;         // readings flagged with an error code
  double lds_strength_flag = 0.005;  // readings with the strength-warning bit (+16384)
  double drain_idle = 0.002;         // battery percent per second, scanner off and motors still
  double drain_driving = 0.02;       // more, per second, while wheels, brush or vacuum run
  double charge_rate = 0.1;          // percent per second on the base
  // The two drop sensors look down from the front corners: this far ahead of the wheel axle
  // and to each side of the centre (as far out as the wheels, so a wheel meets no drop the
  // sensor on its side has not seen first).
  double drop_ahead_mm = 110.0;
  double drop_side_mm = 125.0;
  double drop_floor_mm = 12.0;  // what a sensor reads over flat floor
  double drop_max_mm = 100.0;   // its range: a deeper drop reads this
  uint64_t seed = 1;
};

struct Pose {
  double x = 0, y = 0, theta = 0;  // mm, mm, radians
};

// What a reading of the scanner is on the wire: a range, or an error code with distance 0.
struct LaserReading {
  int32_t distance_mm = 0;
  int32_t intensity = 0;
  uint16_t error = 0;
};

class BotvacBody {
 public:
  BotvacBody(const Grid& grid, Cell base, BodyConfig config = {});

  void advance(Duration dt);

  // Wheels: distances are relative to where the wheels are now; the longer one runs at
  // @p speed and the other is scaled to finish with it. A new move replaces the running one.
  void move(double left_mm, double right_mm, double speed);
  void set_wheels_enabled(bool on);  // off: the wheels stop at once
  void set_brush_rpm(int32_t rpm) { brush_rpm_ = rpm; }
  void set_vacuum_percent(int32_t percent) { vacuum_percent_ = percent; }
  void set_lds_rotating(bool on) { lds_rotating_ = on; }
  void set_lifted(bool lifted);  // a wheel drops: the wheels stop
  // Puts the robot elsewhere without the odometry knowing (a kidnapped robot, or one lifted
  // out of a drop: it stays lifted until set_lifted(false)).
  void place(Pose pose) {
    pose_ = pose;
    fallen_ = false;
  }
  void set_charge(double percent) { charge_ = percent; }
  // A drop in the floor the map does not show (an open drain, a loading-dock edge, a step
  // down): @p depth_mm below the floor over the whole cell; 0 closes it. It stops neither the
  // laser nor the bumpers; a wheel that rolls onto it falls in and the robot is stuck, lifted.
  void set_drop(Cell cell, double depth_mm);

  const Pose& pose() const { return pose_; }
  // On its base, facing out: where it starts.
  const Pose& home() const { return home_; }
  bool moving() const { return left_left_ != 0.0 || right_left_ != 0.0; }
  bool wheels_enabled() const { return wheels_enabled_; }
  // Cumulative wheel travel as the encoders count it (with slip), whole millimetres.
  int64_t left_position_mm() const { return int64_t(left_odometry_); }
  int64_t right_position_mm() const { return int64_t(right_odometry_); }
  double charge() const { return charge_; }
  bool on_base() const;
  bool charging() const { return on_base() && charge_ < 100.0; }
  bool lifted() const { return lifted_; }
  bool fallen() const { return fallen_; }  // a wheel went over a drop
  // The closest a wheel has come to a drop, in mm (infinite without drops): the margin left.
  double closest_to_drop_mm() const { return closest_to_drop_; }
  struct DropReadings {
    int32_t left_mm = 0, right_mm = 0;  // from the sensor to the floor below it
  };
  DropReadings drop_readings() const;
  bool lds_rotating() const { return lds_rotating_; }
  int32_t brush_rpm() const { return brush_rpm_; }
  int32_t vacuum_percent() const { return vacuum_percent_; }

  struct Bumpers {
    bool left_side = false, left_front = false, right_front = false, right_side = false;
    bool any() const { return left_side || left_front || right_front || right_side; }
  };
  Bumpers bumpers() const;

  // One revolution of the scanner (index = degrees counter-clockwise from forward); zeros when
  // it does not turn.
  std::array<LaserReading, 360> scan();
  // The true range from the scanner along @p angle (world radians) to the first obstacle or
  // the map's edge, capped at lds_max_mm.
  double ray(double angle) const;

 private:
  bool blocked(double x, double y) const;  // the disc would overlap an obstacle there
  double depth_at(double x, double y) const;
  // The point @p ahead_mm in front of the axle and @p side_mm to the left (negative: right).
  std::pair<double, double> body_point(const Pose& p, double ahead_mm, double side_mm) const;
  bool wheel_over_drop(const Pose& p);  // and notes how close the wheels came
  void step(double dt_s);

  const Grid& grid_;
  Cell base_;
  BodyConfig config_;
  std::mt19937_64 rng_;
  Pose pose_;
  Pose home_;
  double left_left_ = 0, right_left_ = 0;    // of the running move, mm (signed)
  double left_speed_ = 0, right_speed_ = 0;  // mm/s (unsigned)
  double left_odometry_ = 0, right_odometry_ = 0;
  bool wheels_enabled_ = true;
  bool lifted_ = false;
  bool fallen_ = false;
  double closest_to_drop_ = INFINITY;
  std::map<std::pair<int32_t, int32_t>, double> drops_;  // (x, y) -> depth in mm
  bool lds_rotating_ = false;
  int32_t brush_rpm_ = 0, vacuum_percent_ = 0;
  double charge_ = 100.0;
};

}  // namespace roboclean::sim
