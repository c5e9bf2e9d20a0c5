// What a simulated floor shows: to a sensor riding on a robot, the material of each cell the
// robot cleans; to the operator, where every robot is, its way ahead, dirt and cleaned cells.
// Only the simulator has one (real robots do not report positions).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agents/geometry.hpp"
#include "agents/task.hpp"
#include "base/time.hpp"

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

  struct RobotSpot {
    RobotId robot = 0;
    Cell cell;
    std::string phase;  ///< docked, stopped, to zone, cleaning, to base, recharging
    std::optional<ZoneId> zone;
    int32_t legs = 0;  ///< legs begun in the current or last run (several: recharged mid-run)
    bool beeping = false;
  };
  struct Layers {
    int32_t width = 0;
    int32_t height = 0;
    std::vector<uint8_t> cleaned;                          ///< per cell: 1 = cleaned recently
    std::vector<std::pair<uint32_t, double>> dirt;         ///< dirty cells: index, dust units
    std::vector<std::pair<uint32_t, std::string>> spills;  ///< cells holding a marked material
  };

  virtual ~FloorView() = default;
  /// Sets the one listener, called on the executor for every cell a robot cleans; an empty
  /// function removes it.
  virtual void on_cell_cleaned(CellListener listener) = 0;
  /// Where each robot is now.
  virtual std::vector<RobotSpot> robot_spots() const = 0;
  /// The floor's cells; "recently" is within @p recent of factory time.
  virtual Layers layers(Duration recent) const = 0;
  /// The cells @p robot will cover next: the rest of its leg, then the rest of its sweep.
  virtual std::vector<Cell> route_ahead(RobotId robot, size_t max_cells) const = 0;
};

}  // namespace roboclean
