// The affine map between the factory grid and one Valetudo robot's own frame (integer cm, origin
// top-left, y down), fitted from point pairs a plant engineer measured (docs/valetudo.md).
#pragma once

#include <array>
#include <vector>

#include "agents/geometry.hpp"
#include "base/result.hpp"

namespace roboclean::valetudo {

// A point in the robot's frame, in cm.
struct RobotPoint {
  double x = 0;
  double y = 0;
  friend bool operator==(const RobotPoint&, const RobotPoint&) = default;
};

// One measured pair: grid cell (its centre) and where the robot's frame puts it.
struct CalibrationPoint {
  Cell cell;
  RobotPoint robot;
  friend bool operator==(const CalibrationPoint&, const CalibrationPoint&) = default;
};

// A box in the robot's frame, as Valetudo's zones are: integer cm, x0 < x1, y0 < y1.
struct RobotBox {
  int64_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

class Calibration {
 public:
  /// Least-squares affine fit (exact for three points). Fails on fewer than three points, on
  /// points that lie on one line, or on a fit that folds the plane flat.
  static Result<Calibration> fit(const std::vector<CalibrationPoint>& points);

  RobotPoint to_robot(double grid_x, double grid_y) const;
  RobotPoint cell_centre(Cell c) const { return to_robot(c.x + 0.5, c.y + 0.5); }
  // Grid coordinates (cells, fractional) of a robot-frame point.
  std::array<double, 2> to_grid(RobotPoint p) const;
  Cell to_cell(RobotPoint p) const;
  /// How far (in cells) each measured robot point lands from its cell's centre.
  std::vector<double> residuals_in_cells() const;
  /// The side of one grid cell in the robot's frame (cm), from the fit's scale.
  double cell_size_cm() const;
  /// Whether the grid's axes lie along the robot's (any multiple of 90 degrees, within
  /// @p tolerance radians): then a zone's box covers it exactly.
  bool axis_aligned(double tolerance = 0.02) const;

  /// The boxes that cover @p zone: one when the frames are aligned; otherwise the zone cut
  /// into at most @p max_boxes strips across its longer side, each sent as its bounding box
  /// (a rotated rectangle can only be over-covered).
  std::vector<RobotBox> boxes_for(const Rect& zone, int32_t max_boxes) const;

 private:
  // robot = m * (gx, gy, 1)
  std::array<double, 6> m_{};
  std::vector<CalibrationPoint> points_;
};

}  // namespace roboclean::valetudo
