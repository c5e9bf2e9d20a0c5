#include "simulator_backend/sim_world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace roboclean::sim {
namespace {

constexpr int64_t kBeepSteps = 10;
// A zone too big for one charge starts only with enough for this share of its sweep (or a
// nearly full battery): the first leg should be worth the trip.
constexpr double kFirstLegShare = 0.25;

// splitmix64: small, seedable and the same on every platform.
uint64_t next_random(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

bool adjacent(Cell a, Cell b) {
  return manhattan(a, b) == 1;
}

}  // namespace

const char* to_string(SimWorld::Phase phase) {
  switch (phase) {
    case SimWorld::Phase::Docked:
      return "docked";
    case SimWorld::Phase::Stopped:
      return "stopped";
    case SimWorld::Phase::ToZone:
      return "to zone";
    case SimWorld::Phase::Cleaning:
      return "cleaning";
    case SimWorld::Phase::ToBase:
      return "to base";
    case SimWorld::Phase::Recharging:
      return "recharging";
  }
  return "?";
}

SimWorld::SimWorld(FactoryMap map, SimulatorConfig config)
    : map_(std::move(map)),
      config_(config),
      estimator_(map_.grid),
      routes_(map_.grid),
      dirt_(map_.grid.cell_count(), 0.0),
      dirt_material_(map_.grid.cell_count(), 0),
      cleaned_at_(map_.grid.cell_count(), -1),
      blocked_(map_.grid.cell_count(), 0),
      rng_state_(config.seed) {
  const auto& bases = map_.grid.bases();
  robots_.resize(bases.size());
  for (size_t i = 0; i < bases.size(); ++i) {
    robots_[i].id = RobotId(i + 1);
    robots_[i].base = robots_[i].pos = bases[i];
  }
  for (size_t i = 0; i < map_.grid.cell_count(); ++i) {
    if (map_.grid.at(map_.grid.cell_at(i)) == CellKind::Empty) empty_cells_.push_back(uint32_t(i));
  }
}

SimWorld::Robot* SimWorld::find(RobotId id) {
  return id >= 1 && size_t(id) <= robots_.size() ? &robots_[size_t(id) - 1] : nullptr;
}
const SimWorld::Robot* SimWorld::find(RobotId id) const {
  return id >= 1 && size_t(id) <= robots_.size() ? &robots_[size_t(id) - 1] : nullptr;
}

Result<SimWorld::Robot*> SimWorld::reachable(RobotId id) {
  Robot* r = find(id);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("robot {}: no such robot", id));
  if (!r->online) return fail(Errc::Offline, fmt::format("robot {}: offline", id));
  return r;
}

std::optional<std::vector<Cell>> SimWorld::route(Cell from, Cell to) {
  if (!quarantines_.empty()) {
    routes_.set_blocked(&blocked_);
    auto around = routes_.route(from, to);
    routes_.set_blocked(nullptr);
    if (around) return around;
    if (routes_.route(from, to)) ++quarantine_crossings_;  // no way around: through it
  }
  return routes_.route(from, to);
}

void SimWorld::quarantine(TaskId key, const std::vector<Cell>& cells) {
  std::vector<Cell>& held = quarantines_[key];
  for (Cell c : cells) {
    if (!map_.grid.contains(c)) continue;
    held.push_back(c);
    blocked_[map_.grid.index(c)] = 1;
  }
  // Robots on their way re-plan the rest of a route that crosses it.
  for (Robot& r : robots_) {
    if (r.phase != Phase::ToZone && r.phase != Phase::ToBase) continue;
    bool crosses = std::any_of(r.route.begin() + std::ptrdiff_t(r.route_next), r.route.end(),
                               [&](Cell c) { return quarantined(c) && c != r.route.back(); });
    if (!crosses) continue;
    if (auto around = route(r.pos, r.route.back())) {
      r.route = std::move(*around);
      r.route_next = 0;
    }
  }
}

void SimWorld::lift_quarantine(TaskId key) {
  if (quarantines_.erase(key) == 0) return;
  std::fill(blocked_.begin(), blocked_.end(), 0);
  for (const auto& [k, cells] : quarantines_) {
    for (Cell c : cells)
      blocked_[map_.grid.index(c)] = 1;
  }
}

int64_t SimWorld::material_cells() const {
  return std::count_if(dirt_material_.begin(), dirt_material_.end(),
                       [](MaterialId m) { return m != 0; });
}

void SimWorld::step() {
  ++steps_;
  for (Robot& r : robots_)
    step_robot(r);
  spawn_dirt();
}

void SimWorld::step_robot(Robot& r) {
  if (r.paused) return;
  switch (r.phase) {
    case Phase::Docked:
      r.charge = std::min(100.0, r.charge + config_.charge_per_step);
      return;
    case Phase::Recharging:
      r.charge = std::min(100.0, r.charge + config_.charge_per_step);
      if (r.charge >= 100.0) resume_after_charge(r);
      return;
    case Phase::Stopped:
      return;
    case Phase::ToZone:
      ++r.stats.busy_steps;
      walk(r);
      if (r.route_next >= r.route.size()) {
        r.phase = Phase::Cleaning;
        begin_cell(r);
      }
      break;
    case Phase::Cleaning:
      ++r.stats.busy_steps;
      if (r.route_next < r.route.size()) {
        walk(r);  // detour around obstacle cells inside the zone
        if (r.route_next == r.route.size()) begin_cell(r);
        break;
      }
      r.charge -= config_.drain_per_clean_step;
      if (++r.clean_progress >= int(kCleanStepsPerCell)) finish_cell(r);
      break;
    case Phase::ToBase:
      walk(r);
      if (r.route_next >= r.route.size()) {
        r.phase = r.leg_home ? Phase::Recharging : Phase::Docked;
        r.leg_home = false;
        r.route.clear();
      }
      return;  // a low battery on the way home changes nothing
  }
  if ((r.phase == Phase::ToZone || r.phase == Phase::Cleaning) && r.charge <= config_.low_battery) {
    if (r.in_legs && r.phase == Phase::Cleaning) {
      head_home_to_recharge(r);
    } else {
      ++r.stats.runs_aborted;
      head_home(r, kRunIncomplete);
    }
  }
}

// Like a Botvac D7 on a house clean: home on the reserve, charge, then back to the next cell
// of the sweep that is not clean yet.
void SimWorld::head_home_to_recharge(Robot& r) {
  ++r.stats.recharges;
  r.clean_progress = 0;  // the cell it was on is cleaned again from the start
  auto path = route(r.pos, r.base);
  r.route = path ? std::move(*path) : std::vector<Cell>{};
  r.route_next = 0;
  r.leg_home = !r.route.empty();
  r.phase = r.route.empty() ? Phase::Recharging : Phase::ToBase;
}

void SimWorld::resume_after_charge(Robot& r) {
  if (r.sweep_next >= r.sweep.size()) {
    ++r.stats.runs_completed;
    head_home(r, kRunCompleted);
    return;
  }
  ++r.legs;
  auto path = route(r.pos, r.sweep[r.sweep_next]);
  r.route = path ? std::move(*path) : std::vector<Cell>{};
  r.route_next = 0;
  r.phase = Phase::ToZone;
  if (r.route.empty()) {
    r.phase = Phase::Cleaning;
    begin_cell(r);
  }
}

void SimWorld::walk(Robot& r) {
  if (r.route_next >= r.route.size()) return;
  r.pos = r.route[r.route_next++];
  r.charge -= config_.drain_per_travel_step;
  ++r.stats.travel_cells;
  track_allergen(r);
}

// Only with the vacuum off: a robot sweeping (or arriving on the cell it sweeps first) picks
// the material up instead.
void SimWorld::track_allergen(Robot& r) {
  bool vacuum_on =
      r.phase == Phase::Cleaning || (r.phase == Phase::ToZone && r.route_next == r.route.size());
  if (vacuum_on || !carry_traces_) return;
  size_t i = map_.grid.index(r.pos);
  if (dirt_material_[i] != 0) {
    r.carried = dirt_material_[i];
    r.carry_cells = kTraceCells;
    return;
  }
  if (r.carry_cells == 0) return;
  --r.carry_cells;
  dirt_material_[i] = r.carried;
  dirt_[i] += kTraceUnits;
  ++traces_laid_;
}

// The robot stands on sweep[sweep_next] (or moves there through a detour first).
void SimWorld::begin_cell(Robot& r) {
  r.route.clear();
  r.route_next = 0;
  r.clean_progress = 0;
  if (r.sweep_next >= r.sweep.size()) {
    ++r.stats.runs_completed;
    head_home(r, kRunCompleted);
  } else {
    r.pos = r.sweep[r.sweep_next];
  }
}

void SimWorld::finish_cell(Robot& r) {
  Cell c = r.sweep[r.sweep_next];
  size_t i = map_.grid.index(c);
  double picked = config_.dust_per_cell + dirt_[i];
  if (cell_listener_) {
    cell_listener_(CleanedCell{r.id, c, r.zone ? std::optional(r.zone->id) : std::nullopt,
                               dirt_material_[i], dirt_[i]});
  }
  dirt_[i] = 0.0;
  dirt_material_[i] = 0;
  cleaned_at_[i] = steps_;
  r.bin += picked;
  ++r.stats.cleaned_cells;
  ++r.sweep_next;
  if (r.bin >= config_.bin_capacity) {
    r.bin = config_.bin_capacity;
    r.out_of_service = true;
    ++r.stats.runs_aborted;
    head_home(r, kBinFullAlert);
    return;
  }
  // Skip free cells the robot cannot reach from here (walled-off pockets inside the zone).
  while (r.sweep_next < r.sweep.size()) {
    Cell next = r.sweep[r.sweep_next];
    if (adjacent(c, next)) {
      begin_cell(r);  // moving to a neighbour is part of the ten cleaning steps
      return;
    }
    auto path = routes_.route(c, next);  // inside the zone it sweeps: quarantine or not
    if (path && !path->empty()) {
      path->pop_back();  // the last move into the cell is part of cleaning it
      r.route = std::move(*path);
      r.route_next = 0;
      r.clean_progress = 0;
      if (r.route.empty()) begin_cell(r);
      return;
    }
    ++r.sweep_next;
  }
  begin_cell(r);
}

void SimWorld::head_home(Robot& r, const char* alert) {
  r.alert = alert;
  r.in_legs = false;
  r.leg_home = false;
  r.zone.reset();
  r.sweep.clear();
  r.sweep_next = 0;
  r.clean_progress = 0;
  r.paused = false;
  auto path = route(r.pos, r.base);
  r.route = path ? std::move(*path) : std::vector<Cell>{};
  r.route_next = 0;
  r.phase = r.route.empty() ? Phase::Docked : Phase::ToBase;
}

void SimWorld::spawn_dirt() {
  if (empty_cells_.empty()) return;
  dirt_due_ += config_.dirt_per_hour_per_1000_cells / 3600.0 * double(empty_cells_.size()) / 1000.0;
  while (dirt_due_ >= 1.0) {
    dirt_due_ -= 1.0;
    uint32_t i = empty_cells_[next_random(rng_state_) % empty_cells_.size()];
    dirt_[i] += config_.dirt_units;
  }
}

Result<void> SimWorld::clean_zone(RobotId id, const Zone& zone, int32_t skip) {
  auto r = reachable(id);
  if (!r) return std::unexpected(r.error());
  Robot& robot = **r;
  if (robot.out_of_service) {
    return fail(Errc::Rejected, fmt::format("robot {}: dust bin full, empty it first", id));
  }
  if (robot.phase != Phase::Docked && robot.phase != Phase::Stopped) {
    return fail(Errc::Rejected, fmt::format("robot {}: busy ({})", id, to_string(robot.phase)));
  }
  if (auto ok = validate_zone(zone, map_.grid); !ok) return ok;
  auto sweep = sweep_order(map_.grid, zone.rect);
  size_t first = skip > 0 && size_t(skip) < sweep.size() ? size_t(skip) : 0;
  Cell target = first > 0 ? sweep[first] : *first_free_cell(map_.grid, zone.rect);
  auto path = route(robot.pos, target);
  if (!path) {
    return fail(Errc::Invalid, fmt::format("robot {}: zone {} cannot be reached from {}", id,
                                           zone.id, to_string(robot.pos)));
  }
  // Out, sweep and back home must leave the charge above the low-battery level (where the robot
  // heads home) by the start reserve. A zone that no full charge covers is cleaned in legs; it
  // needs enough for the way there and back and a first stretch of cleaning.
  auto back = estimator_.base_to_zone(size_t(id - 1), zone.rect);
  double travel = config_.drain_per_travel_step * double(path->size() + size_t(back.value_or(0)));
  double sweeping =
      config_.drain_per_clean_step * double(kCleanStepsPerCell) * double(sweep.size() - first);
  double reserve = config_.low_battery + config_.start_reserve;
  bool in_legs = travel + sweeping + reserve > 100.0;
  double need =
      in_legs ? travel + reserve + kFirstLegShare * sweeping : travel + sweeping + reserve;
  if (in_legs && travel + reserve >= 100.0) {
    return fail(Errc::Invalid,
                fmt::format("robot {}: zone {} is too far for one charge", id, zone.id));
  }
  if (robot.charge < std::min(need, 100.0 - config_.start_reserve)) {
    return fail(Errc::Rejected, fmt::format("robot {}: battery {:.0f}% is too low for zone {} "
                                            "(needs {:.0f}%)",
                                            id, robot.charge, zone.id, need));
  }
  robot.in_legs = in_legs;
  robot.leg_home = false;
  robot.legs = 1;
  robot.zone = zone;
  robot.sweep = std::move(sweep);
  robot.sweep_next = first;
  robot.route = std::move(*path);
  robot.route_next = 0;
  robot.alert.clear();
  robot.paused = false;
  robot.phase = Phase::ToZone;
  if (robot.route.empty()) {
    robot.phase = Phase::Cleaning;
    begin_cell(robot);
  }
  return {};
}

Result<void> SimWorld::stop(RobotId id) {
  auto r = reachable(id);
  if (!r) return std::unexpected(r.error());
  Robot& robot = **r;
  if (robot.phase == Phase::ToZone || robot.phase == Phase::Cleaning || robot.in_legs)
    ++robot.stats.runs_aborted;
  robot.in_legs = false;
  robot.leg_home = false;
  if (robot.phase == Phase::Recharging) {
    robot.phase = Phase::Docked;  // it is on its base already
    robot.alert = kRunIncomplete;
    robot.zone.reset();
    robot.sweep.clear();
  } else if (robot.phase != Phase::Docked) {
    robot.phase = Phase::Stopped;
    if (robot.zone) robot.alert = kRunIncomplete;
    robot.zone.reset();
    robot.route.clear();
    robot.sweep.clear();
  }
  robot.paused = false;
  return {};
}

Result<void> SimWorld::pause(RobotId id) {
  auto r = reachable(id);
  if (!r) return std::unexpected(r.error());
  Robot& robot = **r;
  if (robot.phase == Phase::Docked || robot.phase == Phase::Stopped) {
    return fail(Errc::Rejected, fmt::format("robot {}: nothing to pause", id));
  }
  if (robot.paused) return fail(Errc::Rejected, fmt::format("robot {}: already paused", id));
  robot.paused = true;
  return {};
}

Result<void> SimWorld::resume(RobotId id) {
  auto r = reachable(id);
  if (!r) return std::unexpected(r.error());
  if (!(*r)->paused) return fail(Errc::Rejected, fmt::format("robot {}: not paused", id));
  (*r)->paused = false;
  return {};
}

Result<void> SimWorld::send_to_base(RobotId id) {
  auto r = reachable(id);
  if (!r) return std::unexpected(r.error());
  Robot& robot = **r;
  if (robot.phase == Phase::Docked || robot.phase == Phase::Recharging) {
    return fail(Errc::Rejected, fmt::format("robot {}: already on its base", id));
  }
  if (robot.phase == Phase::ToZone || robot.phase == Phase::Cleaning || robot.in_legs)
    ++robot.stats.runs_aborted;
  head_home(robot, robot.zone ? kRunIncomplete : "");
  return {};
}

Result<RobotStatus> SimWorld::status(RobotId id) const {
  const Robot* r = find(id);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("robot {}: no such robot", id));
  if (!r->online) return fail(Errc::Offline, fmt::format("robot {}: offline", id));
  RobotStatus s;
  s.charge = int32_t(std::lround(std::clamp(r->charge, 0.0, 100.0)));
  s.docked = r->phase == Phase::Docked || r->phase == Phase::Recharging;
  s.charging = s.docked && r->charge < 100.0;
  s.alert = r->alert;
  if (r->zone) {
    s.zone = r->zone->id;
    s.swept = int32_t(r->sweep_next);
  }
  switch (r->phase) {
    case Phase::Docked:
    case Phase::Stopped:
      s.state = RobotState::Idle;
      break;
    case Phase::ToZone:
    case Phase::Cleaning:
      s.state = RobotState::Busy;
      s.action = RobotAction::MapCleaning;
      break;
    case Phase::ToBase:
      s.state = RobotState::Busy;
      s.action = r->leg_home ? RobotAction::SuspendedCleaning : RobotAction::Docking;
      break;
    case Phase::Recharging:
      s.state = RobotState::Busy;
      s.action = RobotAction::SuspendedCleaning;  // what a Botvac reports while it recharges
      break;
  }
  if (r->paused) s.state = RobotState::Paused;
  if (r->out_of_service && r->phase == Phase::Docked) {
    s.state = RobotState::Error;
    s.error = kBinFullError;
    s.alert = kBinFullAlert;
  }
  s.commands = commands_for(s);
  return s;
}

Result<Estimate> SimWorld::estimate(RobotId id, const Zone& zone) {
  const Robot* r = find(id);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("robot {}: no such robot", id));
  return estimator_.estimate(r->pos, size_t(id - 1), zone.rect);
}

std::optional<int64_t> SimWorld::travel_from_here(RobotId id, const Zone& zone) {
  const Robot* r = find(id);
  auto entry = r ? first_free_cell(map_.grid, zone.rect) : std::nullopt;
  auto path = entry ? route(r->pos, *entry) : std::nullopt;
  return path ? std::optional<int64_t>(int64_t(path->size())) : std::nullopt;
}

Result<void> SimWorld::set_online(RobotId id, bool online) {
  Robot* r = find(id);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("robot {}: no such robot", id));
  // Only the link goes: like a Botvac out of Wi-Fi, the robot carries on with its run.
  r->online = online;
  return {};
}

Result<void> SimWorld::set_charge(RobotId id, double percent) {
  Robot* r = find(id);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("robot {}: no such robot", id));
  r->charge = std::clamp(percent, 0.0, 100.0);
  return {};
}

Result<void> SimWorld::find_me(RobotId id) {
  auto r = reachable(id);
  if (!r) return std::unexpected(r.error());
  (*r)->beep_until = steps_ + kBeepSteps;
  return {};
}

std::vector<Cell> SimWorld::route_ahead(RobotId id, size_t max_cells) const {
  std::vector<Cell> out;
  const Robot* r = find(id);
  if (r == nullptr) return out;
  for (size_t i = r->route_next; i < r->route.size() && out.size() < max_cells; ++i)
    out.push_back(r->route[i]);
  for (size_t i = r->sweep_next; i < r->sweep.size() && out.size() < max_cells; ++i)
    out.push_back(r->sweep[i]);
  return out;
}

int32_t SimWorld::legs(RobotId id) const {
  const Robot* r = find(id);
  return r != nullptr ? r->legs : 0;
}

bool SimWorld::beeping(RobotId id) const {
  const Robot* r = find(id);
  return r != nullptr && steps_ < r->beep_until;
}

Result<void> SimWorld::fill_bin(RobotId id) {
  Robot* r = find(id);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("robot {}: no such robot", id));
  r->bin = config_.bin_capacity;
  r->out_of_service = true;
  if (r->phase == Phase::ToZone || r->phase == Phase::Cleaning) {
    ++r->stats.runs_aborted;
    head_home(*r, kBinFullAlert);
  }
  return {};
}

Result<void> SimWorld::empty_bin(RobotId id) {
  Robot* r = find(id);
  if (r == nullptr) return fail(Errc::NotFound, fmt::format("robot {}: no such robot", id));
  r->bin = 0.0;
  r->out_of_service = false;
  if (r->alert == kBinFullAlert) r->alert.clear();
  return {};
}

void SimWorld::add_dirt(Cell cell, double units, MaterialId material) {
  if (!map_.grid.passable(cell)) return;
  size_t i = map_.grid.index(cell);
  dirt_[i] += units;
  if (material != 0) dirt_material_[i] = material;
}

MaterialId SimWorld::material(const std::string& name) {
  auto it = std::find(materials_.begin(), materials_.end(), name);
  if (it != materials_.end()) return MaterialId(it - materials_.begin());
  materials_.push_back(name);
  return MaterialId(materials_.size() - 1);
}

bool SimWorld::online(RobotId id) const {
  return find(id) != nullptr && find(id)->online;
}
Cell SimWorld::position(RobotId id) const {
  return find(id)->pos;
}
SimWorld::Phase SimWorld::phase(RobotId id) const {
  return find(id)->phase;
}
std::optional<ZoneId> SimWorld::zone(RobotId id) const {
  const Robot* r = find(id);
  return r->zone ? std::optional(r->zone->id) : std::nullopt;
}
double SimWorld::charge(RobotId id) const {
  return find(id)->charge;
}
double SimWorld::bin_level(RobotId id) const {
  return find(id)->bin;
}
const RobotStats& SimWorld::stats(RobotId id) const {
  return find(id)->stats;
}

}  // namespace roboclean::sim
