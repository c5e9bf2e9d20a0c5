// The localiser (neato_serial) on an emulated Botvac (simulator): the robot drives a seeded
// random tour of the floor from its base, the localiser follows from its wheel odometry and
// scans, and the run records how far its estimate was from the true pose at every scan. The
// figures of docs/neato-serial.md and the tests that guard them.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "agents/factory_map.hpp"
#include "agents/task.hpp"
#include "neato_serial/localizer.hpp"
#include "simulator_backend/botvac/botvac_body.hpp"

namespace roboclean::scenario {

struct LocalisationOptions {
  RobotId robot = 1;
  int32_t legs = 20;  // straight drives, each after a turn
  uint64_t seed = 1;
  sim::BodyConfig body;
  neato_serial::LocalizerConfig localizer;
  Duration odometry_period{250};
  Duration scan_period{1000};
  // Called before each scan with its number (fault injection: kidnap, a half-flagged scan).
  std::function<void(int32_t scan, sim::BotvacBody&, neato_serial::Ranges&)> before_scan;
  double start_offset_mm = 0;  // the localiser starts this far off the true start (+x)
};

struct LocalisationResult {
  std::vector<double> errors_mm;  // estimate to truth, after each scan
  std::vector<bool> lost;         // the localiser's verdict after each scan
  std::vector<double> fit;        // and how well that scan fitted the map at its estimate
  int64_t driven_mm = 0;
};

LocalisationResult run_localisation(const FactoryMap& map, const LocalisationOptions& options);

// A warehouse hall of side x side cells: walls round it, double racks 4.6 m apart with cross
// aisles, and one base in a corner.
FactoryMap rack_hall(int32_t side);

}  // namespace roboclean::scenario
