// Where the configuration becomes parts: the backend (simulator, Neato or Valetudo), the fleet
// (the agents) and the allergen sensors.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "agents/bus.hpp"
#include "agents/fleet.hpp"
#include "agents/robot_backend.hpp"
#include "base/executor.hpp"
#include "daemon/config/config.hpp"
#include "daemon/service/allergen_pipeline.hpp"
#include "neato_client/neato_config.hpp"

namespace roboclean::service {

// The Neato client's settings from the config (secrets included: never log the result).
neato::NeatoBackendConfig neato_config(const config::DaemonConfig& config);
// The simulator on the config's map, the Neato cloud client or the Valetudo robots (libcurl:
// curl_global_init first).
Result<std::unique_ptr<RobotBackend>> make_backend(Executor& executor,
                                                   const config::DaemonConfig& config);

struct Fleet {
  std::unique_ptr<Bus> bus;
  std::unique_ptr<FleetControl> control;
  std::function<void()> start;
  std::function<void(bool send_robots_home)> shutdown;
  std::string kind;  // what runs, for /status and the log
};

// The allocator agent and its robot agents on an in-process bus. Errc::Invalid for an unknown
// bid strategy (load_config has already checked the name).
Result<Fleet> make_fleet(Executor& executor, RobotBackend& backend,
                         const config::DaemonConfig& config, std::vector<Zone> zones);

// The allergen pipeline of the configured sensors (not started), its log in the logs directory,
// tasks through `submit`. @p floor: the simulated floor emulated sensors look at, or null.
Result<std::unique_ptr<service::AllergenPipeline>> make_sensors(
    Executor& executor, FleetControl& fleet, const Clock& clock, const config::DaemonConfig& config,
    RobotBackend& backend, AllergenTasks::Submit submit);

}  // namespace roboclean::service
