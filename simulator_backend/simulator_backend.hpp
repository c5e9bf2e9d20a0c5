// RobotBackend on the simulated factory: commands go to the SimWorld, which an executor timer
// advances one step per `step_period`. It is also the FloorView of emulated sensors.
#pragma once

#include <functional>
#include <memory>

#include "agents/in_flight.hpp"
#include "agents/robot_backend.hpp"
#include "base/executor.hpp"
#include "simulator_backend/sim_world.hpp"

namespace roboclean::sim {

class SimulatorBackend final : public RobotBackend, public FloorView {
 public:
  SimulatorBackend(Executor& executor, std::unique_ptr<SimWorld> world, Duration step_period);
  ~SimulatorBackend() override;
  SimulatorBackend(const SimulatorBackend&) = delete;
  SimulatorBackend& operator=(const SimulatorBackend&) = delete;

  // Advancing the world: start() begins, stop() ends it once the replies in flight are out.
  void start() override;
  void stop(Duration grace, StoppedCallback stopped) override;

  SimWorld& world() { return *world_; }
  Duration step_period() const { return step_period_; }

  void discover(DiscoverCallback done) override;
  void query_status(RobotId robot, StatusCallback done) override;
  void clean_zone(RobotId robot, const Zone& zone, CommandCallback done) override;
  void resume_zone(RobotId robot, const Zone& zone, int32_t swept, CommandCallback done) override;
  void stop_cleaning(RobotId robot, CommandCallback done) override;
  void pause(RobotId robot, CommandCallback done) override;
  void resume(RobotId robot, CommandCallback done) override;
  void send_to_base(RobotId robot, CommandCallback done) override;
  void find_me(RobotId robot, CommandCallback done) override;
  void bin_emptied(RobotId robot, CommandCallback done) override;
  Result<Estimate> estimate(RobotId robot, const Zone& zone) override;
  std::optional<int64_t> travel_from_here(RobotId robot, const Zone& zone) override;
  void quarantine(TaskId key, const std::vector<Cell>& cells) override {
    world_->quarantine(key, cells);
  }
  void lift_quarantine(TaskId key) override { world_->lift_quarantine(key); }
  FloorView* floor_view() override { return this; }
  void on_cell_cleaned(CellListener listener) override;
  std::vector<RobotSpot> robot_spots() const override;
  Layers layers(Duration recent) const override;
  std::vector<Cell> route_ahead(RobotId robot, size_t max_cells) const override;

 private:
  void tick();
  void halt();
  void reply(CommandCallback done, const std::function<Result<void>()>& act);

  Executor& executor_;
  std::unique_ptr<SimWorld> world_;
  Duration step_period_;
  Executor::TimerId timer_ = 0;
  bool running_ = false;
  bool stopped_ = false;
  InFlight in_flight_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace roboclean::sim
