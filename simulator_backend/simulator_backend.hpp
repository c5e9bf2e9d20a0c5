// RobotBackend on the simulated factory: commands go to the SimWorld, which an executor timer
// advances one step per `step_period`.
#pragma once

#include <memory>

#include "agents/executor.hpp"
#include "agents/robot_backend.hpp"
#include "simulator_backend/sim_world.hpp"

namespace roboclean::sim {

class SimulatorBackend final : public RobotBackend {
 public:
  SimulatorBackend(Executor& executor, std::unique_ptr<SimWorld> world, Duration step_period);
  ~SimulatorBackend() override;
  SimulatorBackend(const SimulatorBackend&) = delete;
  SimulatorBackend& operator=(const SimulatorBackend&) = delete;

  // Starts or stops advancing the world.
  void start();
  void halt();

  SimWorld& world() { return *world_; }
  Duration step_period() const { return step_period_; }

  void discover(DiscoverCallback done) override;
  void query_status(RobotId robot, StatusCallback done) override;
  void clean_zone(RobotId robot, const Zone& zone, CommandCallback done) override;
  void stop(RobotId robot, CommandCallback done) override;
  void pause(RobotId robot, CommandCallback done) override;
  void resume(RobotId robot, CommandCallback done) override;
  void send_to_base(RobotId robot, CommandCallback done) override;
  Result<Estimate> estimate(RobotId robot, const Zone& zone) override;

 private:
  void tick();
  void reply(CommandCallback done, Result<void> result);

  Executor& executor_;
  std::unique_ptr<SimWorld> world_;
  Duration step_period_;
  Executor::TimerId timer_ = 0;
  bool running_ = false;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace roboclean::sim
