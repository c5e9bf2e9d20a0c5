#include "daemon/service/wiring.hpp"

#include <fmt/format.h>

#include "agents/allocator_agent.hpp"
#include "agents/bid_strategy.hpp"
#include "agents/in_process_bus.hpp"
#include "base/logging.hpp"
#include "daemon/config/step_period.hpp"
#include "neato_client/neato_backend.hpp"
#include "neato_serial/serial_backend.hpp"
#include "simulator_backend/simulator_backend.hpp"
#include "valetudo_client/valetudo_backend.hpp"

namespace roboclean::service {

neato::NeatoBackendConfig neato_config(const config::DaemonConfig& config) {
  const config::NeatoSettings& n = config.neato;
  neato::NeatoBackendConfig c;
  c.beehive_url = n.beehive_url;
  c.nucleo_url = n.nucleo_url;
  c.vendor = n.vendor;
  c.auth = n.auth == config::NeatoSettings::Auth::Token ? neato::AuthMode::Token
                                                        : neato::AuthMode::Password;
  c.email = n.email;
  c.password = n.password.reveal();
  c.token = n.token.reveal();
  c.ca_file = n.ca_file;
  c.pinned_public_key = n.pinned_public_key;
  c.robots = n.robots;
  c.zones = n.zones;
  c.create_boundaries = n.create_boundaries;
  c.factory_map = config.factory_map;
  // The Nth robot charges at the Nth base of the factory map (checked by load_config).
  for (size_t i = 0; i < n.robots.size(); ++i)
    c.placements.push_back({n.robots[i], i});
  return c;
}

valetudo::ValetudoBackendConfig valetudo_config(const config::DaemonConfig& config) {
  valetudo::ValetudoBackendConfig c;
  for (const auto& r : config.valetudo.robots)
    c.robots.push_back({r.url, r.username, r.password.reveal(), r.calibration, r.map_id});
  c.factory_map = config.factory_map;
  c.map_period = config.valetudo.pose_interval;
  c.follow_state = config.valetudo.follow_state;
  return c;
}

neato_serial::SerialBackendConfig neato_serial_config(const config::DaemonConfig& config) {
  neato_serial::SerialBackendConfig c;
  for (const auto& r : config.neato_serial.robots)
    c.robots.push_back({r.device, r.start});
  c.factory_map = config.factory_map;
  c.watchdog = config.neato_serial.watchdog;
  return c;
}

Result<std::unique_ptr<RobotBackend>> make_backend(Executor& executor,
                                                   const config::DaemonConfig& config) {
  if (config.backend == config::BackendKind::Simulator) {
    auto world = std::make_unique<sim::SimWorld>(*config.factory_map, config.simulator.rates);
    for (const auto& spill : config.simulator.spills) {
      sim::MaterialId material = world->material(spill.material);
      for (int32_t y = spill.rect.y0; y < spill.rect.y1; ++y) {
        for (int32_t x = spill.rect.x0; x < spill.rect.x1; ++x)
          world->add_dirt(Cell{x, y}, spill.units, material);
      }
    }
    Duration step = config::step_period(*config.factory_map, config.simulator.step_period);
    return std::make_unique<sim::SimulatorBackend>(executor, std::move(world), step);
  }
  if (config.backend == config::BackendKind::Valetudo)
    return std::make_unique<valetudo::ValetudoBackend>(executor, valetudo_config(config));
  if (config.backend == config::BackendKind::NeatoSerial) {
    static const SystemClock clock;
    return std::make_unique<neato_serial::SerialBackend>(executor, neato_serial_config(config),
                                                         clock);
  }
  return std::make_unique<neato::NeatoBackend>(executor, neato_config(config));
}

Result<Fleet> make_fleet(Executor& executor, RobotBackend& backend,
                         const config::DaemonConfig& config, std::vector<Zone> zones) {
  auto strategy = make_strategy(config.strategy);
  if (!strategy) return std::unexpected(strategy.error());
  AllocatorConfig ac;
  ac.seed = config.seed;
  ac.grid = config.factory_map ? &config.factory_map->grid : nullptr;
  ac.agent.poll_interval = config.poll_interval;
  ac.agent.bid_timeout = config.bid_timeout;
  ac.agent.preempt = config.preempt;
  // One estimate step in factory time: the simulator's step; for real robots one second.
  ac.agent.step = config.backend == config::BackendKind::Simulator
                      ? config::step_period(*config.factory_map, config.simulator.step_period)
                      : Duration(1000);
  if (config.backend == config::BackendKind::Simulator) {
    // The bids plan with the simulated robots' own battery (a Botvac's figures otherwise).
    const auto& sim = config.simulator.rates;
    ac.agent.battery = BatteryModel{sim.drain_per_travel_step, sim.drain_per_clean_step,
                                    sim.charge_per_step, sim.low_battery};
  }
  auto bus = std::make_unique<InProcessBus>(executor);
  auto allocator = std::make_unique<AllocatorAgent>(executor, backend, *bus, std::move(*strategy),
                                                    ac, std::move(zones));
  AllocatorAgent* raw = allocator.get();
  std::string kind = fmt::format("contract net, {} bids", raw->strategy().name());
  return Fleet{std::move(bus), std::move(allocator), [raw] { raw->start(); },
               [raw](bool home) { raw->shutdown(home); }, kind};
}

Result<std::unique_ptr<service::AllergenPipeline>> make_sensors(
    Executor& executor, FleetControl& fleet, const Clock& clock, const config::DaemonConfig& config,
    RobotBackend& backend, AllergenTasks::Submit submit) {
  service::AllergenPipelineConfig pc;
  pc.sensors = config.sensors;
  pc.log_path = config.logs_dir + "/allergens.jsonl";
  pc.submit = std::move(submit);
  pc.log = [log = logger("sensors")](const std::string& line) { log->info("{}", line); };
  pc.containment.hold = [&backend, log = pc.log](TaskId task, const std::vector<Cell>& cells) {
    std::string where;
    for (Cell c : cells)
      where += fmt::format("{}({}, {})", where.empty() ? "" : " ", c.x, c.y);
    log(fmt::format("allergen task {}: cells {} quarantined until it is done", task, where));
    backend.quarantine(task, cells);
  };
  pc.containment.release = [&backend](TaskId task) { backend.lift_quarantine(task); };
  return service::AllergenPipeline::create(executor, fleet, clock, std::move(pc),
                                           backend.floor_view());
}

}  // namespace roboclean::service
