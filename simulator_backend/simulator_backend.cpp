#include "simulator_backend/simulator_backend.hpp"

#include <string>
#include <utility>

namespace roboclean::sim {

SimulatorBackend::SimulatorBackend(Executor& executor, std::unique_ptr<SimWorld> world,
                                   Duration step_period)
    : executor_(executor), world_(std::move(world)), step_period_(step_period) {}

SimulatorBackend::~SimulatorBackend() {
  *alive_ = false;
  halt();
}

void SimulatorBackend::start() {
  if (running_) return;
  running_ = true;
  timer_ = executor_.schedule_after(step_period_, [this] { tick(); });
}

void SimulatorBackend::halt() {
  running_ = false;
  executor_.cancel(timer_);
}

void SimulatorBackend::tick() {
  if (!running_) return;
  world_->step();
  timer_ = executor_.schedule_after(step_period_, [this] { tick(); });
}

// Replies go through post() so that no callback runs inside the call that asked for it.
void SimulatorBackend::reply(CommandCallback done, Result<void> result) {
  executor_.post([alive = alive_, done = std::move(done), result = std::move(result)]() mutable {
    if (*alive) done(std::move(result));
  });
}

void SimulatorBackend::discover(DiscoverCallback done) {
  std::vector<RobotInfo> robots;
  for (size_t i = 1; i <= world_->robot_count(); ++i) {
    robots.push_back({RobotId(i), "Sim Botvac " + std::to_string(i), "BotVacD7Connected"});
  }
  executor_.post([alive = alive_, done = std::move(done), robots = std::move(robots)]() mutable {
    if (*alive) done(std::move(robots));
  });
}

void SimulatorBackend::query_status(RobotId robot, StatusCallback done) {
  executor_.post([alive = alive_, done = std::move(done), s = world_->status(robot)]() mutable {
    if (*alive) done(std::move(s));
  });
}

void SimulatorBackend::clean_zone(RobotId robot, const Zone& zone, CommandCallback done) {
  reply(std::move(done), world_->clean_zone(robot, zone));
}
void SimulatorBackend::stop(RobotId robot, CommandCallback done) {
  reply(std::move(done), world_->stop(robot));
}
void SimulatorBackend::pause(RobotId robot, CommandCallback done) {
  reply(std::move(done), world_->pause(robot));
}
void SimulatorBackend::resume(RobotId robot, CommandCallback done) {
  reply(std::move(done), world_->resume(robot));
}
void SimulatorBackend::send_to_base(RobotId robot, CommandCallback done) {
  reply(std::move(done), world_->send_to_base(robot));
}
Result<Estimate> SimulatorBackend::estimate(RobotId robot, const Zone& zone) {
  return world_->estimate(robot, zone);
}

}  // namespace roboclean::sim
