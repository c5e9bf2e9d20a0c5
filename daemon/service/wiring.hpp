// Where the configuration becomes parts: the backend (simulator or Neato), the fleet (the agents)
// and the allergen sensors. The seams for the parts still being built are marked TODO(lead).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "agents/bus.hpp"
#include "agents/executor.hpp"
#include "agents/fleet.hpp"
#include "agents/robot_backend.hpp"
#include "daemon/config/config.hpp"
#include "daemon/service/task_intake.hpp"

namespace roboclean::service {

struct Backend {
  std::unique_ptr<RobotBackend> backend;
  std::function<void()> start;  // begin stepping the simulation / connecting to the cloud
  std::function<void()> halt;
};

// Errc::Unsupported for a backend this build cannot make yet.
Result<Backend> make_backend(Executor& executor, const config::DaemonConfig& config);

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

// Starts the configured sensors, delivering hits through `on_hit` on the executor.
// @returns how many run; sensors that cannot start are logged and skipped.
size_t start_sensors(Executor& executor, const config::DaemonConfig& config,
                     std::function<void(const config::SensorSettings&, const AllergenHit&)> on_hit);

}  // namespace roboclean::service
