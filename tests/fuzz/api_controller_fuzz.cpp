// The control API's handlers (daemon/api/controller) with method, path, query and body from the
// input, on the real allocator and task intake over the simulator in virtual time, with an
// in-memory SQLite store. The input holds up to 8 requests separated by \x1e, each
// "METHOD /path?query\n<body>"; the path is routed as HttpApi routes it (ids as -?\d+) and the
// query decoded as cpp-httplib decodes it. Every reply must be a status and a body that is valid
// JSON (or the /metrics text); an exception or a sanitizer report is a crash.
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>

#include "agents/allocator_agent.hpp"
#include "agents/in_process_bus.hpp"
#include "base/virtual_executor.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/api/event_hub.hpp"
#include "daemon/config/config_load.hpp"
#include "daemon/service/fleet_recorder.hpp"
#include "daemon/service/task_intake.hpp"
#include "simulator_backend/simulator_backend.hpp"
#include "tests/fuzz/fuzz_support.hpp"

// After Eigen (through the config headers): clang 19 misparses Eigen 3.4's products when
// cpp-httplib comes first.
#include <httplib.h>

namespace {

using namespace roboclean;
using namespace std::chrono_literals;
using Call = api::ApiReply (api::Controller::*)(const api::ApiRequest&);

struct Route {
  std::string method;
  std::regex path;
  Call call;
};

// The routes of daemon/api/http_api.cpp (kRoutes), with "{id}" as httplib captures it.
const std::vector<Route>& routes() {
  static const std::vector<Route> r = [] {
    using C = api::Controller;
    const std::pair<const char*, const char*> table[] = {{"GET", "/api/v1/status"},
                                                         {"GET", "/api/v1/robots"},
                                                         {"GET", "/api/v1/robots/{id}"},
                                                         {"POST", "/api/v1/robots/{id}/commands"},
                                                         {"GET", "/api/v1/zones"},
                                                         {"POST", "/api/v1/zones"},
                                                         {"PUT", "/api/v1/zones/{id}"},
                                                         {"DELETE", "/api/v1/zones/{id}"},
                                                         {"GET", "/api/v1/tasks"},
                                                         {"GET", "/api/v1/tasks/{id}"},
                                                         {"POST", "/api/v1/tasks"},
                                                         {"DELETE", "/api/v1/tasks/{id}"},
                                                         {"PATCH", "/api/v1/tasks/{id}"},
                                                         {"GET", "/api/v1/alerts"},
                                                         {"GET", "/api/v1/alerts/{id}"},
                                                         {"POST", "/api/v1/alerts/{id}/ack"},
                                                         {"GET", "/api/v1/record"},
                                                         {"GET", "/api/v1/auctions"},
                                                         {"POST", "/api/v1/speech"},
                                                         {"GET", "/api/v1/map"},
                                                         {"GET", "/api/v1/floor"},
                                                         {"GET", "/api/v1/sensors"},
                                                         {"GET", "/metrics"}};
    const Call calls[] = {&C::status,      &C::robots,   &C::robot,       &C::command_robot,
                          &C::zones,       &C::add_zone, &C::update_zone, &C::delete_zone,
                          &C::tasks,       &C::task,     &C::add_task,    &C::cancel_task,
                          &C::update_task, &C::alerts,   &C::alert,       &C::acknowledge_alert,
                          &C::record,      &C::auctions, &C::speech,      &C::map,
                          &C::floor,       &C::sensors,  &C::metrics};
    std::vector<Route> out;
    for (size_t i = 0; i < std::size(table); ++i) {
      std::string p = table[i].second;
      if (auto at = p.find("{id}"); at != std::string::npos) p.replace(at, 4, R"((-?\d+))");
      out.push_back({table[i].first, std::regex(p), calls[i]});
    }
    return out;
  }();
  return r;
}

const config::DaemonConfig& example_config() {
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

// One daemon's worth of fleet, fresh for each input so that a crash reproduces from its file.
struct Fleet {
  Fleet()
      : store(store::make_memory_store()),
        backend(executor,
                std::make_unique<sim::SimWorld>(*example_config().factory_map,
                                                example_config().simulator.rates),
                Duration(1000)),
        allocator(executor, backend, bus, std::move(*make_strategy("paper")), allocator_config(),
                  example_config().zones),
        recorder(executor, *store, hub, metrics),
        intake(executor, allocator, *store, metrics),
        controller(executor, allocator, *store, intake, metrics, info, 1h) {
    info.version = "fuzz";
    info.backend = "simulator";
    info.strategy = "paper";
    info.started = executor.now();
    info.map = example_config().factory_map;
    allocator.add_observer(&recorder);
    if (!intake.init()) std::abort();
    backend.start();
    allocator.start();
    executor.run_for(2s);
  }
  ~Fleet() {
    allocator.shutdown(false);
    backend.stop(0ms, [] {});
    executor.run_for(2s);
  }
  static AllocatorConfig allocator_config() {
    AllocatorConfig ac;
    ac.grid = &example_config().factory_map->grid;
    return ac;
  }

  VirtualExecutor executor{TimePoint(std::chrono::hours(24 * 365 * 50))};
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

void check_reply(const api::ApiReply& reply) {
  if (reply.status < 100 || reply.status > 599) std::abort();
  if (reply.content_type == "application/json" && !nlohmann::json::accept(reply.body))
    std::abort();  // a handler answered something that is not JSON
}

void handle(Fleet& fleet, std::string_view request) {
  size_t eol = request.find('\n');
  std::string_view line = request.substr(0, eol);
  std::string body(eol == std::string_view::npos ? std::string_view{} : request.substr(eol + 1));
  size_t space = line.find(' ');
  if (space == std::string_view::npos) return;
  std::string method(line.substr(0, space));
  std::string target(line.substr(space + 1));
  std::string path = target, query;
  if (auto q = target.find('?'); q != std::string::npos) {
    path = target.substr(0, q);
    query = target.substr(q + 1);
  }
  path = httplib::detail::decode_url(path, false);
  for (const Route& route : routes()) {
    std::smatch m;
    if (route.method != method || !std::regex_match(path, m, route.path)) continue;
    api::ApiRequest ar;
    if (m.size() > 1) ar.params["id"] = m[1].str();
    httplib::Params params;
    httplib::detail::parse_query_text(query, params);
    for (const auto& [k, v] : params)
      ar.query.emplace(k, v);
    ar.body = std::move(body);
    ar.client = "127.0.0.1";
    api::ApiReply reply = (fleet.controller.*route.call)(ar);
    if (reply.later) {
      // As HttpApi does: the answer is delivered once, later, on the loop.
      auto answers = std::make_shared<int>(0);
      reply.later([answers](api::ApiReply late) {
        if (++*answers > 1) std::abort();
        check_reply(late);
      });
      fleet.executor.run_for(1s);
      return;
    }
    check_reply(reply);  // CSV (the record) is checked as text
    return;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto parts = fuzz::split_parts(fuzz::as_text(data, size));
  if (parts.size() > 8) parts.resize(8);
  Fleet fleet;
  for (std::string_view request : parts) {
    handle(fleet, request);
    fleet.executor.run_for(1s);  // let auctions and robots move between requests
  }
  return 0;
}
