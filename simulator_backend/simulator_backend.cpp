#include "simulator_backend/simulator_backend.hpp"

#include <string>
#include <utility>

namespace roboclean::sim {

SimulatorBackend::SimulatorBackend(Executor& executor, std::unique_ptr<SimWorld> world,
                                   Duration step_period)
    : executor_(executor),
      world_(std::move(world)),
      step_period_(step_period),
      in_flight_(executor) {}

SimulatorBackend::~SimulatorBackend() {
  *alive_ = false;
  halt();
}

void SimulatorBackend::start() {
  if (running_ || stopped_) return;
  running_ = true;
  timer_ = executor_.schedule_after(step_period_, [this] { tick(); });
}

void SimulatorBackend::stop(Duration grace, StoppedCallback stopped) {
  stopped_ = true;
  in_flight_.drain(grace, [this, stopped = std::move(stopped)] {
    halt();
    stopped();
  });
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
void SimulatorBackend::reply(CommandCallback done, const std::function<Result<void>()>& act) {
  Result<void> result = stopped_ ? fail(Errc::Offline, "the simulator is stopping") : act();
  executor_.post([alive = alive_, done = in_flight_.track(std::move(done)),
                  result = std::move(result)]() mutable {
    if (*alive) done(std::move(result));
  });
}

void SimulatorBackend::discover(DiscoverCallback done) {
  std::vector<RobotInfo> robots;
  for (size_t i = 1; i <= world_->robot_count(); ++i) {
    robots.push_back({RobotId(i), "Sim Botvac " + std::to_string(i), "BotVacD7Connected"});
  }
  executor_.post([alive = alive_, done = in_flight_.track(std::move(done)),
                  robots = std::move(robots)]() mutable {
    if (*alive) done(std::move(robots));
  });
}

void SimulatorBackend::query_status(RobotId robot, StatusCallback done) {
  executor_.post([alive = alive_, done = in_flight_.track(std::move(done)),
                  s = world_->status(robot)]() mutable {
    if (*alive) done(std::move(s));
  });
}

void SimulatorBackend::clean_zone(RobotId robot, const Zone& zone, CommandCallback done) {
  reply(std::move(done), [&] { return world_->clean_zone(robot, zone); });
}
void SimulatorBackend::resume_zone(RobotId robot, const Zone& zone, int32_t swept,
                                   CommandCallback done) {
  reply(std::move(done), [&] { return world_->clean_zone(robot, zone, swept); });
}
void SimulatorBackend::stop_cleaning(RobotId robot, CommandCallback done) {
  reply(std::move(done), [&] { return world_->stop(robot); });
}
void SimulatorBackend::pause(RobotId robot, CommandCallback done) {
  reply(std::move(done), [&] { return world_->pause(robot); });
}
void SimulatorBackend::resume(RobotId robot, CommandCallback done) {
  reply(std::move(done), [&] { return world_->resume(robot); });
}
void SimulatorBackend::send_to_base(RobotId robot, CommandCallback done) {
  reply(std::move(done), [&] { return world_->send_to_base(robot); });
}
void SimulatorBackend::find_me(RobotId robot, CommandCallback done) {
  reply(std::move(done), [&] { return world_->find_me(robot); });
}
void SimulatorBackend::bin_emptied(RobotId robot, CommandCallback done) {
  reply(std::move(done), [&] { return world_->empty_bin(robot); });
}
Result<Estimate> SimulatorBackend::estimate(RobotId robot, const Zone& zone) {
  return world_->estimate(robot, zone);
}
std::optional<int64_t> SimulatorBackend::travel_from_here(RobotId robot, const Zone& zone) {
  return world_->travel_from_here(robot, zone);
}

void SimulatorBackend::on_cell_cleaned(CellListener listener) {
  if (!listener) {
    world_->on_cell_cleaned({});
    return;
  }
  world_->on_cell_cleaned([this, listener = std::move(listener)](const sim::CleanedCell& c) {
    const auto& names = world_->materials();
    bool marked = c.material != 0 && c.material < names.size();
    listener(FloorView::CleanedCell{c.robot, c.cell, c.zone, marked ? names[c.material] : ""});
  });
}

std::vector<FloorView::RobotSpot> SimulatorBackend::robot_spots() const {
  std::vector<RobotSpot> out;
  for (RobotId id = 1; id <= RobotId(world_->robot_count()); ++id) {
    out.push_back(RobotSpot{id, world_->position(id), to_string(world_->phase(id)),
                            world_->zone(id), world_->legs(id), world_->beeping(id)});
  }
  return out;
}

// One simulated step is one second of factory time.
FloorView::Layers SimulatorBackend::layers(Duration recent) const {
  const Grid& g = world_->grid();
  Layers l;
  l.width = g.width();
  l.height = g.height();
  l.cleaned.assign(g.cell_count(), 0);
  const int64_t since =
      world_->steps() - std::chrono::duration_cast<std::chrono::seconds>(recent).count();
  const auto& names = world_->materials();
  for (size_t i = 0; i < g.cell_count(); ++i) {
    int64_t at = world_->cleaned_at(i);
    if (at >= 0 && at >= since) l.cleaned[i] = 1;
    if (double d = world_->dirt_at(i); d > 0.0) l.dirt.emplace_back(uint32_t(i), d);
    if (MaterialId m = world_->material_at(i); m != 0 && m < names.size())
      l.spills.emplace_back(uint32_t(i), names[m]);
  }
  return l;
}

std::vector<Cell> SimulatorBackend::route_ahead(RobotId robot, size_t max_cells) const {
  return world_->route_ahead(robot, max_cells);
}

}  // namespace roboclean::sim
