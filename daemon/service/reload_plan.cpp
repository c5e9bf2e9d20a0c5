#include "daemon/service/reload_plan.hpp"

#include <tuple>

namespace roboclean::service {
namespace {

using config::BackendKind;
using config::DaemonConfig;

// A row over one part of the config; `get` is a generic lambda returning a reference to it.
template <class Get>
ReloadSetting field(std::string_view key, Apply apply, Get get) {
  return {key, apply,
          [get](const DaemonConfig& a, const DaemonConfig& b) { return !(get(a) == get(b)); },
          [get](DaemonConfig& to, const DaemonConfig& from) { get(to) = get(from); }};
}

// A rate of backend.simulator (sim::SimulatorConfig), by its TOML key.
template <class Member>
ReloadSetting rate(std::string_view key, Member member) {
  return field(
      key, Apply::Restart, [member](auto& c) -> auto& { return c.simulator.rates.*member; });
}

// The map's content too: a reload re-reads the file even when its path stays.
bool same_map(const std::shared_ptr<const FactoryMap>& a,
              const std::shared_ptr<const FactoryMap>& b) {
  if (a == b) return true;
  if (!a || !b) return false;
  if (a->robot_count != b->robot_count || a->step_ms != b->step_ms ||
      a->grid.width() != b->grid.width() || a->grid.height() != b->grid.height()) {
    return false;
  }
  for (size_t i = 0; i < a->grid.cell_count(); ++i) {
    if (a->grid.at_index(i) != b->grid.at_index(i)) return false;
  }
  return true;
}

void keep_map(DaemonConfig& to, const DaemonConfig& from) {
  to.factory_map_path = from.factory_map_path;
  to.factory_map = from.factory_map;
}

// What [[sensors]] can set. The rest of AllergenSensorConfig (link, references, quality,
// backoff, white_tile, white_check but its interval) is filled in by code, not read from the
// file.
auto sensor_settings(const nir::AllergenSensorConfig& s) {
  return std::tie(s.name, s.transport, s.address, s.rfcomm_channel, s.robot, s.zone, s.model_path,
                  s.consecutive, s.allergens, s.min_score, s.priority, s.deadline, s.scan_interval,
                  s.warm_up, s.white_check.drift_check_interval, s.white_tile_on_base,
                  s.emulator_library, s.emulator_noise, s.emulator_seed);
}

bool same_sensors(const DaemonConfig& a, const DaemonConfig& b) {
  if (a.sensors.size() != b.sensors.size()) return false;
  for (size_t i = 0; i < a.sensors.size(); ++i) {
    if (sensor_settings(a.sensors[i]) != sensor_settings(b.sensors[i])) return false;
  }
  return true;
}

std::vector<ReloadSetting> make_table() {
  using R = sim::SimulatorConfig;
  return {
      // Bookkeeping: which drop-ins were read.
      field(
          "conf.d", Apply::Config, [](auto& c) -> auto& { return c.files; }),
      // The backend and what it was built from.
      field(
          "backend.kind", Apply::Restart, [](auto& c) -> auto& { return c.backend; }),
      {"backend.simulator.map", Apply::Restart,
       [](const DaemonConfig& a, const DaemonConfig& b) {
         return a.simulator.map_path != b.simulator.map_path ||
                (a.backend == BackendKind::Simulator && b.backend == BackendKind::Simulator &&
                 !same_map(a.factory_map, b.factory_map));
       },
       [](DaemonConfig& to, const DaemonConfig& from) {
         to.simulator.map_path = from.simulator.map_path;
         keep_map(to, from);
       }},
      rate("backend.simulator.drain_per_travel_step", &R::drain_per_travel_step),
      rate("backend.simulator.drain_per_clean_step", &R::drain_per_clean_step),
      rate("backend.simulator.charge_per_step", &R::charge_per_step),
      rate("backend.simulator.low_battery", &R::low_battery),
      rate("backend.simulator.start_reserve", &R::start_reserve),
      rate("backend.simulator.bin_capacity", &R::bin_capacity),
      rate("backend.simulator.dust_per_cell", &R::dust_per_cell),
      rate("backend.simulator.dirt_per_hour_per_1000_cells", &R::dirt_per_hour_per_1000_cells),
      rate("backend.simulator.dirt_units", &R::dirt_units),
      rate("backend.simulator.seed", &R::seed),
      field(
          "backend.simulator.step_period", Apply::Restart,
          [](auto& c) -> auto& { return c.simulator.step_period; }),
      field(
          "backend.simulator.adhoc", Apply::Planner,
          [](auto& c) -> auto& { return c.simulator.adhoc; }),
      field(
          "backend.simulator.spills", Apply::Restart,
          [](auto& c) -> auto& { return c.simulator.spills; }),
      // All of it, secrets included (compared, never printed): the client logs in at start.
      field(
          "backend.neato", Apply::Restart, [](auto& c) -> auto& { return c.neato; }),
      field(
          "backend.valetudo", Apply::Restart, [](auto& c) -> auto& { return c.valetudo; }),
      field(
          "backend.neato_serial", Apply::Restart, [](auto& c) -> auto& { return c.neato_serial; }),
      {"factory.map", Apply::Restart,
       [](const DaemonConfig& a, const DaemonConfig& b) {
         // With the simulator this is backend.simulator.map.
         return (a.backend != BackendKind::Simulator || b.backend != BackendKind::Simulator) &&
                (a.factory_map_path != b.factory_map_path ||
                 !same_map(a.factory_map, b.factory_map));
       },
       keep_map},
      // Inline [[zones]] and factory.zones_file.
      field(
          "zones", Apply::Zones, [](auto& c) -> auto& { return c.zones; }),
      field(
          "fleet.strategy", Apply::Restart, [](auto& c) -> auto& { return c.strategy; }),
      field(
          "fleet.poll_interval", Apply::Restart, [](auto& c) -> auto& { return c.poll_interval; }),
      field(
          "fleet.bid_timeout", Apply::Restart, [](auto& c) -> auto& { return c.bid_timeout; }),
      field(
          "fleet.preempt", Apply::Restart, [](auto& c) -> auto& { return c.preempt.enabled; }),
      field(
          "fleet.preempt_priority", Apply::Restart,
          [](auto& c) -> auto& { return c.preempt.priority; }),
      field(
          "fleet.max_suspensions", Apply::Restart,
          [](auto& c) -> auto& { return c.preempt.max_suspensions; }),
      field(
          "fleet.preempt_min_gain", Apply::Restart,
          [](auto& c) -> auto& { return c.preempt.min_gain; }),
      field(
          "fleet.seed", Apply::Restart, [](auto& c) -> auto& { return c.seed; }),
      field(
          "fleet.default_deadline", Apply::DefaultDeadline,
          [](auto& c) -> auto& { return c.default_deadline; }),
      field(
          "schedule", Apply::Planner, [](auto& c) -> auto& { return c.schedule; }),
      {"sensors", Apply::Restart,
       [](const DaemonConfig& a, const DaemonConfig& b) { return !same_sensors(a, b); },
       [](DaemonConfig& to, const DaemonConfig& from) { to.sensors = from.sensors; }},
      field(
          "speech", Apply::Restart, [](auto& c) -> auto& { return c.speech; }),
      field(
          "api.listen", Apply::Restart, [](auto& c) -> auto& { return c.api.listen; }),
      field(
          "api.socket", Apply::Restart, [](auto& c) -> auto& { return c.api.socket; }),
      field(
          "api.token_file", Apply::Restart, [](auto& c) -> auto& { return c.api.token_file; }),
      field(
          "api.static_dir", Apply::Restart, [](auto& c) -> auto& { return c.api.static_dir; }),
      field(
          "api.allow_remote", Apply::Restart, [](auto& c) -> auto& { return c.api.allow_remote; }),
      field(
          "api.allowed_hosts", Apply::Restart,
          [](auto& c) -> auto& { return c.api.allowed_hosts; }),
      field(
          "api.max_event_streams", Apply::Restart,
          [](auto& c) -> auto& { return c.api.max_event_streams; }),
      // All of it, the password included (compared, never printed): the link is made at start.
      field(
          "mqtt", Apply::Restart, [](auto& c) -> auto& { return c.mqtt; }),
      field(
          "paths.state_dir", Apply::Restart, [](auto& c) -> auto& { return c.state_dir; }),
      field(
          "paths.logs_dir", Apply::Restart, [](auto& c) -> auto& { return c.logs_dir; }),
      field(
          "log.level", Apply::LogLevels, [](auto& c) -> auto& { return c.log.level; }),
      field(
          "log.components", Apply::LogLevels, [](auto& c) -> auto& { return c.log.components; }),
      // Read at the next daily prune.
      field(
          "store.retention", Apply::Config, [](auto& c) -> auto& { return c.store_retention; }),
      // Read when the service stops.
      field(
          "stop.send_robots_home", Apply::Config,
          [](auto& c) -> auto& { return c.send_robots_home_on_stop; }),
  };
}

}  // namespace

std::span<const ReloadSetting> reload_table() {
  static const std::vector<ReloadSetting> table = make_table();
  return table;
}

ReloadPlan plan_reload(const DaemonConfig& running, const DaemonConfig& fresh) {
  ReloadPlan plan;
  for (const auto& s : reload_table()) {
    if (!s.changed(running, fresh)) continue;
    if (s.apply == Apply::Restart) {
      plan.restart_needed.emplace_back(s.key);
    } else {
      plan.applied.emplace_back(s.key);
      plan.steps |= 1u << unsigned(s.apply);
    }
  }
  return plan;
}

void keep_restart_settings(DaemonConfig& fresh, const DaemonConfig& running) {
  for (const auto& s : reload_table()) {
    if (s.apply == Apply::Restart) s.keep(fresh, running);
  }
}

}  // namespace roboclean::service
