// The simulated factory floor: robots, battery, dust bins and dirt, advanced one step at a time.
// Pure state machine; SimulatorBackend drives it from an executor.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agents/estimates.hpp"
#include "agents/factory_map.hpp"
#include "agents/pathfinding.hpp"
#include "agents/robot_status.hpp"
#include "agents/zone.hpp"
#include "base/result.hpp"
#include "simulator_backend/sim_config.hpp"

namespace roboclean::sim {

using MaterialId = uint8_t;  // 0 = ordinary dust; others index SimWorld::materials()

// The simulator reports run ends and a full bin with the Neato codes of agents/robot_status.hpp.
inline constexpr const char* kRunCompleted = kAlertRunCompleted;
inline constexpr const char* kRunIncomplete = kAlertRunIncomplete;
inline constexpr const char* kBinFullAlert = kAlertBinFull;
inline constexpr const char* kBinFullError = kErrorBinFull;

// Allergen carried on wheels: a robot that drives over a cell with an uncleaned material (any
// but dust) with its vacuum off (travelling) leaves a trace of it (kTraceUnits) on each of the
// next kTraceCells cells it drives over so that have none. Cleaning a cell removes it, as any
// dirt.
inline constexpr int32_t kTraceCells = 5;
inline constexpr double kTraceUnits = 0.2;

struct RobotStats {
  int64_t travel_cells = 0;
  int64_t cleaned_cells = 0;
  int64_t busy_steps = 0;  // travelling or cleaning
  int64_t runs_completed = 0;
  int64_t runs_aborted = 0;
  int64_t recharges = 0;  // mid-run trips home to recharge
};

struct CleanedCell {
  RobotId robot;
  Cell cell;
  std::optional<ZoneId> zone;
  MaterialId material;
  double dirt;
};

class SimWorld {
 public:
  // Recharging: docked in the middle of a run too big for one charge; it resumes when full.
  enum class Phase : uint8_t { Docked, Stopped, ToZone, Cleaning, ToBase, Recharging };

  SimWorld(FactoryMap map, SimulatorConfig config);

  const Grid& grid() const { return map_.grid; }
  const FactoryMap& map() const { return map_; }
  const SimulatorConfig& config() const { return config_; }
  int64_t steps() const { return steps_; }
  size_t robot_count() const { return robots_.size(); }

  // Advances every robot and the dirt by one step.
  void step();

  // Commands, as the Neato API offers them. Robots are numbered from 1.
  // `skip`: cells of the zone's sweep already done by an earlier, suspended run.
  Result<void> clean_zone(RobotId robot, const Zone& zone, int32_t skip = 0);
  Result<void> stop(RobotId robot);
  Result<void> pause(RobotId robot);
  Result<void> resume(RobotId robot);
  Result<void> send_to_base(RobotId robot);
  Result<void> find_me(RobotId robot);  // beeps for a few steps (the floor view shows it)
  Result<RobotStatus> status(RobotId robot) const;
  Result<Estimate> estimate(RobotId robot, const Zone& zone);
  // Steps from where the robot stands to the zone's first free cell.
  std::optional<int64_t> travel_from_here(RobotId robot, const Zone& zone);
  // Computes a zone's route tables now rather than on its first use (part of loading the zones).
  void prepare_zone(const Zone& zone) { (void)estimator_.base_to_zone(0, zone.rect); }

  // Containment: travel avoids these cells (a way around where one exists) until lifted. A
  // robot sweeping a zone crosses its own cells as it cleans them.
  void quarantine(TaskId key, const std::vector<Cell>& cells);
  void lift_quarantine(TaskId key);
  bool quarantined(Cell c) const { return blocked_[map_.grid.index(c)] != 0; }
  // Routes that had to cross a quarantine, having no way around it.
  int64_t quarantine_crossings() const { return quarantine_crossings_; }
  // Whether wheels carry traces (kTraceCells): on in scenarios, which measure the spread; off
  // by default, so that the daemon's simulated factory keeps a spill where it was put.
  void set_carry_traces(bool on) { carry_traces_ = on; }
  // Cells that got a trace of allergen from a robot's wheels, and cells with any material now.
  int64_t traces_laid() const { return traces_laid_; }
  int64_t material_cells() const;

  // Fault injection and maintenance.
  Result<void> set_online(RobotId robot, bool online);
  Result<void> set_charge(RobotId robot, double percent);
  Result<void> fill_bin(RobotId robot);   // bin full at once: alert, out of service
  Result<void> empty_bin(RobotId robot);  // an operator emptied it: back in service
  void add_dirt(Cell cell, double units, MaterialId material = 0);
  MaterialId material(const std::string& name);  // registers the name on first use
  const std::vector<std::string>& materials() const { return materials_; }

  // Observation (the real API cannot do this; the dashboard and scenarios can).
  bool online(RobotId robot) const;
  Cell position(RobotId robot) const;
  Phase phase(RobotId robot) const;
  std::optional<ZoneId> zone(RobotId robot) const;  // of the current or last run
  double charge(RobotId robot) const;
  double bin_level(RobotId robot) const;
  int32_t legs(RobotId robot) const;  // legs begun in the current or last run
  bool beeping(RobotId robot) const;
  const RobotStats& stats(RobotId robot) const;
  double dirt_at(Cell c) const { return dirt_[map_.grid.index(c)]; }
  double dirt_at(size_t index) const { return dirt_[index]; }
  MaterialId material_at(size_t index) const { return dirt_material_[index]; }
  // The step a cell was last cleaned at (-1: never).
  int64_t cleaned_at(size_t index) const { return cleaned_at_[index]; }
  std::vector<Cell> route_ahead(RobotId robot, size_t max_cells) const;

  void on_cell_cleaned(std::function<void(const CleanedCell&)> listener) {
    cell_listener_ = std::move(listener);
  }

 private:
  struct Robot {
    RobotId id = 0;
    Cell base;
    Cell pos;
    double charge = 100.0;
    double bin = 0.0;
    bool online = true;
    bool paused = false;
    bool out_of_service = false;
    int64_t beep_until = 0;  // step
    Phase phase = Phase::Docked;
    bool in_legs = false;   // the run needs more than one charge: dock, charge, resume
    bool leg_home = false;  // driving home to recharge mid-run (ToBase)
    int32_t legs = 0;       // legs begun in this run
    std::string alert;
    std::optional<Zone> zone;
    std::vector<Cell> route;  // cells still to walk on the current leg
    size_t route_next = 0;
    std::vector<Cell> sweep;
    size_t sweep_next = 0;
    int clean_progress = 0;
    MaterialId carried = 0;  // on its wheels, for carry_cells more cells
    int32_t carry_cells = 0;
    RobotStats stats;
  };

  Robot* find(RobotId id);
  const Robot* find(RobotId id) const;
  Result<Robot*> reachable(RobotId id);
  void step_robot(Robot& r);
  void walk(Robot& r);  // one travel step along the current leg
  void track_allergen(Robot& r);
  void begin_cell(Robot& r);
  void finish_cell(Robot& r);
  void head_home(Robot& r, const char* alert);
  void head_home_to_recharge(Robot& r);
  void resume_after_charge(Robot& r);
  void spawn_dirt();
  std::optional<std::vector<Cell>> route(Cell from, Cell to);  // travel: around quarantines

  FactoryMap map_;
  SimulatorConfig config_;
  Estimator estimator_;
  RouteFinder routes_;
  std::vector<Robot> robots_;
  std::vector<double> dirt_;
  std::vector<MaterialId> dirt_material_;
  std::vector<int64_t> cleaned_at_;
  std::map<TaskId, std::vector<Cell>> quarantines_;
  std::vector<char> blocked_;  // per cell: in some quarantine
  int64_t quarantine_crossings_ = 0;
  int64_t traces_laid_ = 0;
  bool carry_traces_ = false;
  std::vector<uint32_t> empty_cells_;
  std::vector<std::string> materials_{"dust"};
  std::function<void(const CleanedCell&)> cell_listener_;
  uint64_t rng_state_;
  double dirt_due_ = 0.0;
  int64_t steps_ = 0;
};

const char* to_string(SimWorld::Phase phase);

}  // namespace roboclean::sim
