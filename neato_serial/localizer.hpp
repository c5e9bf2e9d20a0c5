// Where a Botvac is on the factory map, from its wheel odometry and laser scans: a particle
// filter (Monte Carlo localisation) on the grid map, started at the robot's base. It also says
// when it has lost the robot: the particles spread out, or no scan fits the map near them.
//
// Poses are in the floor frame of the map: millimetres along its columns (x) and rows (y), the
// heading from +x towards +y, as the scanner counts its angles.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "agents/grid.hpp"

namespace roboclean::neato_serial {

struct Pose2 {
  double x = 0, y = 0, theta = 0;
};

struct LocalizerConfig {
  int32_t particles = 300;
  double wheel_base_mm = 248.0;
  double lds_offset_mm = 92.5;     // the scanner's distance behind the wheel axle
  double odometry_noise = 0.03;    // per wheel, a fraction of its travel (sigma)
  double odometry_floor_mm = 2.0;  // and at least this much (sigma), per update
  double hit_sigma_mm = 60.0;      // how far a range may miss the wall it hits
  double random_share = 0.05;      // of readings that fit nothing (people, pallets)
  int32_t beam_stride = 6;         // degrees between the beams used
  double max_range_mm = 5000.0;
  double lost_spread_mm = 300.0;  // the particles' spread beyond which the pose is lost
  double lost_fit = 0.7;          // a scan whose beams fit worse than this (0-1) does not fit
  int32_t lost_after = 3;         // consecutive scans that do not fit
  uint64_t seed = 1;
};

// One scan's ranges by degree (counter-clockwise from forward); 0 = no range.
using Ranges = std::array<int32_t, 360>;

class Localizer {
 public:
  Localizer(const Grid& grid, LocalizerConfig config = {});

  // Starts the particles around @p start (mm and radians), spread as given.
  void start(Pose2 start, double spread_mm = 30.0, double spread_rad = 0.05);
  // The wheels moved these many millimetres since the last call.
  void moved(double left_mm, double right_mm);
  // A scan taken where the robot stands now.
  void scanned(const Ranges& ranges);

  Pose2 pose() const { return estimate_; }
  double spread_mm() const { return spread_; }
  // How well the last scan fitted the map at the estimate: the share of its beams near a wall.
  double fit() const { return fit_; }
  bool lost() const { return spread_ > config_.lost_spread_mm || misfits_ >= config_.lost_after; }

  // The distance from a point to the nearest obstacle cell or the map's edge, capped at two
  // cells (what the filter scores a beam's end by).
  double clearance(double x, double y) const;

 private:
  struct Particle {
    Pose2 pose;
    double weight = 1.0;
  };
  void resample();
  void update_estimate();
  bool inside_obstacle(double x, double y) const;

  const Grid& grid_;
  LocalizerConfig config_;
  std::mt19937_64 rng_;
  std::vector<Particle> particles_;
  Pose2 estimate_;
  double spread_ = 0;
  double fit_ = 1.0;
  int32_t misfits_ = 0;
};

}  // namespace roboclean::neato_serial
