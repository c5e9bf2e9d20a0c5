// What a simulated floor shows a sensor riding on a robot: the material of each cell the robot
// cleans. Only the simulator has one; the daemon's emulated NIR sensors look through it.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "agents/geometry.hpp"
#include "agents/task.hpp"

namespace roboclean {

/// The simulated floor, as a capability of a RobotBackend (RobotBackend::floor_view()).
class FloorView {
 public:
  struct CleanedCell {
    RobotId robot = 0;
    Cell cell;
    std::optional<ZoneId> zone;  ///< the zone the robot is cleaning, if any
    std::string material;        ///< what was picked up; empty: ordinary dust
  };
  using CellListener = std::function<void(const CleanedCell&)>;

  virtual ~FloorView() = default;
  /// Sets the one listener, called on the executor for every cell a robot cleans; an empty
  /// function removes it.
  virtual void on_cell_cleaned(CellListener listener) = 0;
};

}  // namespace roboclean
