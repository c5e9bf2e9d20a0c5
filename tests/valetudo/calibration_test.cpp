// The grid <-> robot frame fit: exact on three points, least squares on more, refusing what
// cannot be a calibration, and zone boxes that cover the zone.
#include "valetudo_client/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace roboclean::valetudo {
namespace {

// A robot frame: cm = origin + 50 * R(angle) * grid, then mirrored or not.
RobotPoint truth(double gx, double gy, double angle, bool mirror) {
  const double c = std::cos(angle), s = std::sin(angle);
  const double y = mirror ? -gy : gy;
  return {1200 + 50 * (c * gx - s * y), 900 + 50 * (s * gx + c * y)};
}

CalibrationPoint pair(Cell cell, double angle, bool mirror, double noise = 0) {
  RobotPoint p = truth(cell.x + 0.5, cell.y + 0.5, angle, mirror);
  return {cell, {p.x + noise, p.y - noise}};
}

TEST(Calibration, ThreePointsFitExactlyWhateverTheTurnAndMirror) {
  for (double angle : {0.0, 0.5, 1.5707963, 3.0}) {
    for (bool mirror : {false, true}) {
      auto c = Calibration::fit({pair({4, 2}, angle, mirror), pair({40, 2}, angle, mirror),
                                 pair({4, 30}, angle, mirror)});
      ASSERT_TRUE(c) << c.error().message;
      EXPECT_NEAR(c->cell_size_cm(), 50, 1e-6);
      for (Cell probe : {Cell{0, 0}, Cell{17, 23}, Cell{99, 3}}) {
        EXPECT_EQ(c->to_cell(c->cell_centre(probe)), probe);
        RobotPoint want = truth(probe.x + 0.5, probe.y + 0.5, angle, mirror);
        EXPECT_NEAR(c->cell_centre(probe).x, want.x, 1e-6);
        EXPECT_NEAR(c->cell_centre(probe).y, want.y, 1e-6);
      }
      for (double r : c->residuals_in_cells())
        EXPECT_LT(r, 1e-9);
    }
  }
}

TEST(Calibration, MorePointsAreFittedByLeastSquaresAndTheResidualsShowAWrongPair) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-5, 5);  // 5 cm: a tenth of a cell
  std::vector<CalibrationPoint> points;
  for (Cell c : {Cell{2, 2}, Cell{30, 3}, Cell{3, 25}, Cell{28, 27}, Cell{15, 14}})
    points.push_back(pair(c, 0.2, true, noise(rng)));
  auto good = Calibration::fit(points);
  ASSERT_TRUE(good) << good.error().message;
  for (double r : good->residuals_in_cells())
    EXPECT_LT(r, 0.3);
  points[4].cell = {18, 14};  // the engineer wrote down the wrong cell
  auto bad = Calibration::fit(points);
  ASSERT_TRUE(bad);
  const std::vector<double> residuals = bad->residuals_in_cells();
  EXPECT_GT(*std::max_element(residuals.begin(), residuals.end()), 1.0);
}

TEST(Calibration, RefusesTooFewPointsAndPointsOnOneLine) {
  auto two = Calibration::fit({pair({1, 1}, 0, true), pair({5, 1}, 0, true)});
  ASSERT_FALSE(two);
  EXPECT_NE(two.error().message.find("three or more"), std::string::npos);
  auto line =
      Calibration::fit({pair({1, 1}, 0, true), pair({5, 5}, 0, true), pair({9, 9}, 0, true)});
  ASSERT_FALSE(line);
  EXPECT_NE(line.error().message.find("one line"), std::string::npos) << line.error().message;
}

TEST(Calibration, AnAlignedFrameSendsOneExactBoxATurnedOneStripsThatCoverTheZone) {
  const Rect zone{10, 4, 20, 8};
  auto aligned =
      Calibration::fit({pair({4, 2}, 0, true), pair({40, 2}, 0, true), pair({4, 30}, 0, true)});
  ASSERT_TRUE(aligned);
  auto one = aligned->boxes_for(zone, 5);
  ASSERT_EQ(one.size(), 1u);
  // y is mirrored: grid y 4..8 is robot y 900-400 .. 900-200.
  EXPECT_EQ(one[0].x0, 1700);
  EXPECT_EQ(one[0].x1, 2200);
  EXPECT_EQ(one[0].y0, 500);
  EXPECT_EQ(one[0].y1, 700);

  auto turned = Calibration::fit(
      {pair({4, 2}, 0.4, false), pair({40, 2}, 0.4, false), pair({4, 30}, 0.4, false)});
  ASSERT_TRUE(turned);
  auto strips = turned->boxes_for(zone, 4);
  ASSERT_EQ(strips.size(), 4u);  // never more than the robot takes in one request
  // Every cell of the zone lies in some box.
  for (int32_t y = zone.y0; y < zone.y1; ++y) {
    for (int32_t x = zone.x0; x < zone.x1; ++x) {
      RobotPoint p = turned->cell_centre({x, y});
      bool in = std::any_of(strips.begin(), strips.end(), [&](const RobotBox& b) {
        return p.x >= b.x0 && p.x <= b.x1 && p.y >= b.y0 && p.y <= b.y1;
      });
      EXPECT_TRUE(in) << x << "," << y;
    }
  }
}

}  // namespace
}  // namespace roboclean::valetudo
