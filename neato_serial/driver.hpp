// Our own driving of a Botvac in TestMode: short wheel moves towards points on the factory map,
// each followed by the odometry, the bumpers, wheel drop and drop (cliff) sensors, and a laser
// scan for the localiser.
// Every move is at most max_move_mm, so a host that dies leaves the robot stopped that close to
// where it was told to go (the robot has no dead-man of its own: it runs its last move out).
#pragma once

#include <functional>
#include <optional>

#include "agents/grid.hpp"
#include "base/clock.hpp"
#include "base/result.hpp"
#include "neato_serial/console.hpp"
#include "neato_serial/console_reply.hpp"
#include "neato_serial/localizer.hpp"

namespace roboclean::neato_serial {

struct DriveSettings {
  double speed_mm_s = 250.0;
  double turn_speed_mm_s = 120.0;
  double max_move_mm = 400.0;       // < 0.5 m: see the file comment
  double arrive_mm = 70.0;          // this near a point is there
  double heading_tolerance = 0.15;  // radians off the bearing before a move turns first
  double back_off_mm = 60.0;        // after an unexpected bump
  // After a drop ahead: the sensors fire with the axle 35-110 mm from the edge, and a turn on
  // the spot swings the wheels 124 mm round; this leaves room for both and the pose's error.
  double drop_back_off_mm = 150.0;
  // A drop sensor that reads more than this (mm down to the floor; flat floor reads 10-20) sees
  // a drop ahead: the wheels stop before they reach it. The sensors' place on the robot, to
  // name the cell of the drop.
  int32_t cliff_mm = 40;
  double drop_ahead_mm = 110.0;
  double drop_side_mm = 125.0;
  Duration poll{60};              // between odometry reads while the wheels turn
  Duration move_timeout{10'000};  // a move that has not ended by then is stopped
  Duration lds_spin_up{3'000};    // for the first scan with ranges after SetLDSRotation On
  double start_fit = 0.85;        // of the first scan's beams near a wall, at the start pose
  int32_t brush_rpm = 1400;
  int32_t vacuum_percent = 80;
};

// What the caller wants between two console commands.
enum class Go { On, Hold, Quit };

// How a move towards a point ended.
enum class Arrival {
  Arrived,
  Blocked,  // bumped into something the map does not show: backed off
  Held,     // the caller said Hold or Quit: the wheels are stopped
  Lifted,   // a wheel dropped: the wheels are stopped
  Lost,     // the scans no longer fit the map: the wheels are stopped
  Cliff,    // a drop in the floor ahead (drop_cell()): stopped short of it and backed off
};
const char* to_string(Arrival a);

class Driver {
 public:
  using Check = std::function<Go()>;

  Driver(Console& console, const Grid& grid, const Clock& clock, DriveSettings settings = {},
         LocalizerConfig localizer = {});

  // TestMode On, the scanner on, and the localiser started at @p start; a first scan that does
  // not fit the map there fails with Errc::Rejected (the robot is not where it is said to be).
  Result<void> take_control(Pose2 start);
  // Wheels stopped, brush and vacuum off, the scanner off, TestMode Off.
  Result<void> release();
  bool in_control() const { return in_control_; }
  // Whether the last take_control was refused because its first scan did not fit the map.
  bool start_misfit() const { return start_misfit_; }
  Result<void> set_cleaning(bool on);
  bool cleaning() const { return cleaning_; }

  // Drives to @p x, @p y (mm) in moves of at most max_move_mm; @p check runs between commands.
  Result<Arrival> go_to(double x, double y, const Check& check);
  // Turns on the spot to @p theta (radians).
  Result<Arrival> turn_to(double theta, const Check& check);
  // Disables and re-enables the wheels: the running move ends at once.
  Result<void> stop_wheels();

  Pose2 pose() const { return localizer_.pose(); }
  Cell cell() const;
  bool lost() const { return localizer_.lost(); }
  const Localizer& localizer() const { return localizer_; }
  const std::optional<DigitalSensors>& sensors() const { return sensors_; }
  // Where the drop sensor that last saw a drop was looking, on the estimated pose.
  std::optional<Cell> drop_cell() const { return drop_cell_; }
  int64_t moves() const { return moves_; }
  int64_t bumps() const { return bumps_; }

 private:
  struct MoveEnd {
    bool bumped = false;
    bool lifted = false;
    bool held = false;
    bool cliff = false;
  };
  Result<MoveEnd> run_move(double left_mm, double right_mm, double speed, const Check& check);
  bool drop_seen() const;
  void note_drop_cell();
  Result<void> read_odometry();
  Result<void> read_sensors();
  Result<void> scan();
  Result<void> hold(const Check& check);

  Console& console_;
  const Grid& grid_;
  const Clock& clock_;
  DriveSettings settings_;
  Localizer localizer_;
  double wheel_base_mm_;
  std::optional<MotorState> last_motors_;
  std::optional<DigitalSensors> sensors_;
  std::optional<AnalogSensors> drops_;
  std::optional<Cell> drop_cell_;
  bool in_control_ = false;
  bool start_misfit_ = false;
  bool cleaning_ = false;
  int64_t moves_ = 0;
  int64_t bumps_ = 0;
};

// The pose a robot has on its base cell: its centre, facing its base_exit (a Botvac docks rear
// first).
Pose2 base_pose(const Grid& grid, Cell base);

}  // namespace roboclean::neato_serial
