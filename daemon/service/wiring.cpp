#include "daemon/service/wiring.hpp"

#include <fmt/format.h>

#include "agents/allocator_agent.hpp"
#include "agents/bid_strategy.hpp"
#include "agents/in_process_bus.hpp"
#include "daemon/service/logging.hpp"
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

Result<Fleet> make_fleet(Executor& executor, RobotBackend& backend,
                         const config::DaemonConfig& config, std::vector<Zone> zones) {
  auto strategy = make_strategy(config.strategy);
  if (!strategy) return std::unexpected(strategy.error());
  AllocatorConfig ac;
  ac.seed = config.seed;
  ac.grid = config.factory_map ? &config.factory_map->grid : nullptr;
  ac.agent.poll_interval = config.poll_interval;
  ac.agent.bid_timeout = config.bid_timeout;
  // One estimate step in factory time: the simulator's step; for real robots one second.
  ac.agent.step = config.backend == config::BackendKind::Simulator
                      ? config.simulator.step_period.value_or(
                            Duration(std::max<int32_t>(1, config.factory_map->step_ms)))
                      : Duration(1000);
  auto bus = std::make_unique<InProcessBus>(executor);
  auto allocator = std::make_unique<AllocatorAgent>(executor, backend, *bus, std::move(*strategy),
                                                    ac, std::move(zones));
  AllocatorAgent* raw = allocator.get();
  std::string kind = fmt::format("contract net, {} bids", raw->strategy().name());
  return Fleet{std::move(bus), std::move(allocator), [raw] { raw->start(); },
               [raw](bool home) { raw->shutdown(home); }, kind};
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
