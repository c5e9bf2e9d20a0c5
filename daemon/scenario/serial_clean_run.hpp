// One zone cleaned by the neato_serial backend on an emulated Botvac (a pty, in this process),
// measured on the emulator's true pose: the share of the zone's cells the robot's centre
// visited, the robot's time against the paper's estimate, and what a pallet the map does not
// show or a robot carried off mid-run costs. The figures of docs/neato-serial.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "agents/factory_map.hpp"
#include "agents/task.hpp"
#include "agents/zone.hpp"

namespace roboclean::scenario {

struct SerialCleanOptions {
  RobotId robot = 1;
  uint64_t seed = 1;
  double time_scale = 1.0;           // the emulator's physics against real time
  std::optional<Cell> pallet;        // an obstacle on the floor that the map does not show
  std::optional<int32_t> kidnap_at;  // carry the robot off (2 m, turned) after this many cells
};

struct SerialCleanResult {
  bool swept = false;          // the run reached the end of the sweep
  bool docked = false;         // and the robot was back on its base afterwards
  double coverage = 0;         // of the zone's free cells (on the map) the true centre was in
  double sweep_seconds = 0;    // from the command to the end of the sweep, robot time
  int64_t estimate_steps = 0;  // the paper's MoveTime + CleanTime for the zone
  // With kidnap_at: the robot's verdict, and how far it drove after it was carried off.
  bool lost_reported = false;
  double driven_after_kidnap_mm = 0;
  std::string error;
};

SerialCleanResult run_serial_clean(const FactoryMap& map, const Zone& zone,
                                   const SerialCleanOptions& options);

}  // namespace roboclean::scenario
