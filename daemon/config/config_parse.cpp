// Validation of the merged document, section by section; backend sections are in
// config_backend.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <set>

#include "agents/bid_strategy.hpp"
#include "daemon/api/host_check.hpp"
#include "daemon/config/config_load.hpp"
#include "daemon/config/config_reader.hpp"
#include "daemon/config/config_sections.hpp"
#include "daemon/config/zones_file.hpp"
#include "neato_client/neato_config.hpp"
#include "valetudo_client/valetudo_config.hpp"

namespace roboclean::config {
namespace {

constexpr std::string_view kLevels[] = {"trace", "debug",    "info", "warn",
                                        "error", "critical", "off"};
constexpr std::string_view kComponents[] = {"daemon", "api",     "store",   "fleet",
                                            "agents", "backend", "sensors", "mqtt"};

void parse_api(Section s, const Environment& env, DaemonConfig& c) {
  bool bad_listen = false;  // reported already: no "needs an address" on top
  if (auto listen = s.strings("listen")) {
    c.api.listen.clear();
    for (const auto& a : *listen) {
      auto e = parse_endpoint(a);
      bad_listen = bad_listen || !e || !e->is_tcp();
      if (!e) {
        s.error("listen", fmt::format("\"{}\" is not HOST:PORT: {}", a, e.error().message));
      } else if (!e->is_tcp()) {
        s.error("listen", fmt::format("\"{}\": a Unix socket goes in api.socket", a));
      } else {
        c.api.listen.push_back(std::move(*e));
      }
    }
  }
  if (s.has("socket")) {
    c.api.socket = s.file_path("socket").value_or("");
    if (auto e = parse_socket_path(c.api.socket); !e && !c.api.socket.empty()) {
      s.error("socket", e.error().message);
    }
  } else if (!env.runtime_directory.empty()) {
    c.api.socket = env.runtime_directory + "/api.sock";
  }
  if (auto token = s.file_path("token_file")) c.api.token_file = *token;
  if (auto dir = s.file_path("static_dir")) {
    c.api.static_dir = *dir;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(*dir + "/index.html", ec)) {
      s.error("static_dir", fmt::format("{}: no index.html there (the dashboard's files)", *dir));
    }
  }
  if (c.api.listen.empty() && c.api.socket.empty() && !bad_listen) {
    s.error("listen", "the API needs a TCP address or a Unix socket");
  }
  c.api.allow_remote = s.boolean("allow_remote").value_or(false);
  if (!c.api.allow_remote) {
    for (const auto& e : c.api.listen) {
      if (!api::is_loopback_host(e.host)) {
        s.error("listen", fmt::format("\"{}\" is not a loopback address; the API has no TLS, so "
                                      "set api.allow_remote = true to serve other machines",
                                      e.to_string()));
      }
    }
  }
  if (auto hosts = s.strings("allowed_hosts")) {
    for (const auto& h : *hosts) {
      if (h.empty() || h.size() > kMaxHostName || h.find_first_of(" /:@[]") != std::string::npos) {
        s.error("allowed_hosts", fmt::format("\"{}\" is not a host name (no port)", h));
      }
    }
    c.api.allowed_hosts = *hosts;
  }
  if (auto n = s.integer("max_event_streams", 1, 256)) c.api.max_event_streams = int(*n);
  s.reject_unknown();
}

void parse_paths(Section s, const Environment& env, DaemonConfig& c) {
  c.state_dir = s.file_path("state_dir").value_or(env.state_directory);
  c.logs_dir = s.file_path("logs_dir").value_or(env.logs_directory);
  if (c.state_dir.empty()) {
    s.error("state_dir",
            "not set, and $STATE_DIRECTORY is empty (systemd sets it from "
            "StateDirectory=)");
  }
  if (c.logs_dir.empty() && !c.state_dir.empty()) c.logs_dir = c.state_dir + "/logs";
  if (c.api.token_file.empty() && !c.state_dir.empty())
    c.api.token_file = c.state_dir + "/api-token";
  s.reject_unknown();
}

void parse_store(Section s, DaemonConfig& c) {
  // At least a day: pruning runs daily, and a shorter one would be a typo for "h".
  if (auto v = s.duration("retention", Duration{86'400'000})) c.store_retention = *v;
  s.reject_unknown();
}

void parse_log(Section s, DaemonConfig& c) {
  if (auto level = s.choice("level", kLevels)) c.log.level = *level;
  if (const toml::table* t = s.subtable("components")) {
    Section comp(t, s.key_path("components"), s.errors());
    for (const auto& [key, node] : *t) {
      std::string name(key.str());
      if (std::find(std::begin(kComponents), std::end(kComponents), name) ==
          std::end(kComponents)) {
        comp.errors().add(
            key.source(), comp.key_path(name),
            "unknown component (daemon, api, store, fleet, agents, backend, sensors, mqtt)");
        comp.node(name);
        continue;
      }
      if (auto level = comp.choice(name, kLevels)) c.log.components[name] = *level;
    }
  }
  s.reject_unknown();
}

void parse_fleet(Section s, DaemonConfig& c) {
  if (auto v = s.string("strategy")) {
    auto names = strategy_names();
    if (std::find(names.begin(), names.end(), *v) == names.end()) {
      s.error("strategy",
              fmt::format("\"{}\" is not a bid strategy ({})", *v, fmt::join(names, ", ")));
    }
    c.strategy = *v;
  }
  if (auto v = s.duration("poll_interval", Duration{100})) c.poll_interval = *v;
  if (auto v = s.duration("bid_timeout", Duration{1})) c.bid_timeout = *v;
  if (auto v = s.choice("preempt", {"urgent", "never"})) c.preempt.enabled = *v == "urgent";
  if (auto v = s.integer("preempt_priority", 0, 1000)) c.preempt.priority = int32_t(*v);
  if (auto v = s.integer("max_suspensions", 0, 100)) c.preempt.max_suspensions = int32_t(*v);
  if (auto v = s.duration("preempt_min_gain", Duration{0})) c.preempt.min_gain = *v;
  if (auto v = s.integer("seed", 0, INT64_MAX)) c.seed = uint64_t(*v);
  if (auto v = s.duration("default_deadline", Duration{1000})) c.default_deadline = *v;
  s.reject_unknown();
}

}  // namespace

DaemonConfig parse_config(const toml::table& root, const Environment& env, ErrorList& errors) {
  DaemonConfig c;
  Section top(&root, "", errors);
  if (!top.has("config_version")) {
    top.error("config_version",
              fmt::format("missing (config_version = {} is required)", kConfigVersion));
    top.node("config_version");
  } else if (auto v = top.integer("config_version", 0, INT64_MAX); v && *v != kConfigVersion) {
    top.error("config_version", fmt::format("version {} is not supported; this robocleand reads "
                                            "version {}",
                                            *v, kConfigVersion));
  }
  parse_backend(Section(top.subtable("backend"), "backend", errors), env, c);
  parse_factory(Section(top.subtable("factory"), "factory", errors), c);
  // Inline zones join the zones file's; ids must stay unique across both.
  if (const toml::node* zones = top.node("zones")) {
    (void)zones;
    const Grid* grid = c.factory_map ? &c.factory_map->grid : nullptr;
    auto inline_zones = parse_zones(root, grid, errors);
    for (auto& z : inline_zones) {
      if (std::any_of(c.zones.begin(), c.zones.end(),
                      [&](const Zone& o) { return o.id == z.id; })) {
        errors.add(*zones, "zones", fmt::format("zone id {} is also in the zones file", z.id));
      } else {
        c.zones.push_back(std::move(z));
      }
    }
  }
  parse_fleet(Section(top.subtable("fleet"), "fleet", errors), c);
  // The cloud is not a simulator: without an explicit interval, poll it at its own pace.
  if (c.backend == BackendKind::Neato && !root.at_path("fleet.poll_interval"))
    c.poll_interval = neato::kDefaultPollInterval;
  if (c.backend == BackendKind::Valetudo && !root.at_path("fleet.poll_interval"))
    c.poll_interval = valetudo::kDefaultPollInterval;
  if (c.backend == BackendKind::NeatoSerial && c.neato_serial.watchdog < 3 * c.poll_interval) {
    errors.add_line(fmt::format(
        "backend.neato_serial.watchdog: {} is less than three status polls (fleet.poll_interval "
        "{}): the wheels would stop between polls",
        format_duration(c.neato_serial.watchdog), format_duration(c.poll_interval)));
  }
  parse_schedule(top, c);
  parse_sensors(top, c);
  parse_speech(Section(top.subtable("speech"), "speech", errors), c);
  parse_api(Section(top.subtable("api"), "api", errors), env, c);
  parse_mqtt(Section(top.subtable("mqtt"), "mqtt", errors), env, c);
  parse_paths(Section(top.subtable("paths"), "paths", errors), env, c);
  parse_store(Section(top.subtable("store"), "store", errors), c);
  parse_log(Section(top.subtable("log"), "log", errors), c);
  {
    Section stop(top.subtable("stop"), "stop", errors);
    c.send_robots_home_on_stop = stop.boolean("send_robots_home").value_or(false);
    stop.reject_unknown();
  }
  top.reject_unknown();
  return c;
}

}  // namespace roboclean::config
