// The Controller on the real allocator and task intake over the simulator, in virtual time,
// with an in-memory store: the handlers as robocleand runs them, without HTTP.
#pragma once

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/api/event_hub.hpp"
#include "daemon/config/config_load.hpp"
#include "daemon/service/fleet_recorder.hpp"
#include "daemon/service/task_intake.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace roboclean::testing {

inline const config::DaemonConfig& sim_example_config() {
  static const config::DaemonConfig c = [] {
    config::LoadOptions o;
    o.path = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/roboclean.sim.toml";
    o.env.state_directory = "/nonexistent-state";
    auto loaded = config::load_config(o);
    if (!loaded) std::abort();
    return std::move(*loaded);
  }();
  return c;
}

struct ControllerFleet {
  ControllerFleet()
      : store(store::make_memory_store()),
        backend(executor,
                std::make_unique<sim::SimWorld>(*sim_example_config().factory_map,
                                                sim_example_config().simulator.rates),
                Duration(100)),
        allocator(executor, backend, bus, std::move(*make_strategy("paper")), allocator_config(),
                  sim_example_config().zones),
        recorder(executor, *store, hub, metrics),
        intake(executor, allocator, *store, metrics),
        controller(executor, allocator, *store, intake, metrics, info, std::chrono::hours(1)) {
    info.version = "test";
    info.started = executor.now();
    info.map = sim_example_config().factory_map;
    allocator.add_observer(&recorder);
    if (!intake.init()) std::abort();
    backend.start();
    allocator.start();
    executor.run_for(std::chrono::seconds(2));
  }
  ~ControllerFleet() {
    allocator.shutdown(false);
    backend.stop(Duration(0), [] {});
    executor.run_for(std::chrono::seconds(2));
    allocator.remove_observer(&recorder);
  }
  static AllocatorConfig allocator_config() {
    AllocatorConfig ac;
    ac.grid = &sim_example_config().factory_map->grid;
    return ac;
  }

  // One request as HttpApi hands it over; `target` may carry a query ("/x?a=1").
  api::ApiReply call(api::ApiReply (api::Controller::*handler)(const api::ApiRequest&),
                     const std::string& body = {}, std::string id = {},
                     std::multimap<std::string, std::string> query = {},
                     std::string client = "10.0.0.7") {
    api::ApiRequest r;
    if (!id.empty()) r.params["id"] = std::move(id);
    r.query = std::move(query);
    r.body = body;
    r.client = std::move(client);
    return (controller.*handler)(r);
  }
  static nlohmann::json json_of(const api::ApiReply& reply) {
    return nlohmann::json::parse(reply.body, nullptr, false);
  }

  VirtualExecutor executor{TimePoint(std::chrono::hours(24 * 365 * 55))};
  InProcessBus bus{executor};
  api::Metrics metrics;
  api::EventHub hub;
  api::ServiceInfo info;
  std::unique_ptr<store::Store> store;
  sim::SimulatorBackend backend;
  AllocatorAgent allocator;
  service::FleetRecorder recorder;
  service::TaskIntake intake;
  api::Controller controller;
};

}  // namespace roboclean::testing
