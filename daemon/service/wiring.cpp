#include "daemon/service/wiring.hpp"

#include <fmt/format.h>

#include "daemon/service/logging.hpp"
#include "daemon/service/standby_fleet.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace roboclean::service {

Result<Backend> make_backend(Executor& executor, const config::DaemonConfig& config) {
  if (config.backend == config::BackendKind::Simulator) {
    auto world = std::make_unique<sim::SimWorld>(*config.factory_map, config.simulator.rates);
    Duration step = config.simulator.step_period.value_or(
        Duration(std::max<int32_t>(1, config.factory_map->step_ms)));
    auto sim = std::make_unique<sim::SimulatorBackend>(executor, std::move(world), step);
    sim::SimulatorBackend* raw = sim.get();
    return Backend{std::move(sim), [raw] { raw->start(); }, [raw] { raw->halt(); }};
  }
  // TODO(lead, neato): build neato::NeatoBackendConfig from config.neato (secrets already read:
  // config.neato.password / .token; zone bindings; config.factory_map for estimates) and return
  // the Neato backend here.
  return fail(Errc::Unsupported,
              "backend.kind = \"neato\": the Neato client is not wired into this build yet");
}

Fleet make_fleet(Executor& executor, RobotBackend& backend, const config::DaemonConfig& config,
                 std::vector<Zone> zones) {
  // TODO(lead, issue 3): construct AllocatorAgent(executor, backend, AllocatorConfig{strategy,
  // poll_interval, bid_timeout, seed}, zones) here and start() it. Until then the standby fleet
  // polls the robots and keeps the queue, but allocates nothing.
  std::shared_ptr<const Grid> grid;
  if (config.factory_map)
    grid = std::shared_ptr<const Grid>(config.factory_map, &config.factory_map->grid);
  auto fleet = std::make_unique<StandbyFleet>(executor, backend, config.poll_interval,
                                              std::move(zones), grid);
  StandbyFleet* raw = fleet.get();
  return Fleet{std::move(fleet), [raw] { raw->start(); }, "standby (no allocator yet)"};
}

size_t start_sensors(Executor&, const config::DaemonConfig& config,
                     std::function<void(const config::SensorSettings&, const AllergenHit&)>) {
  // TODO(lead, nir/nirlink): for each config.sensors entry open the transport (BLE GATT bridge,
  // RFCOMM or serial), load the model file and deliver classified hits through on_hit on the
  // executor. TaskIntake::allergen_hit already stores the alert, logs it and makes the task.
  for (const auto& s : config.sensors) {
    logger("sensors")->warn("sensor {} ({} {}): NIR sensors are not wired into this build yet",
                            s.id, config::to_string(s.transport), s.address);
  }
  return 0;
}

}  // namespace roboclean::service
