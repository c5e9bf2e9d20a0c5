#include "daemon/config/config_load.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "base/files.hpp"
#include "daemon/config/config_reader.hpp"
#include "daemon/config/zones_file.hpp"

namespace roboclean::config {
namespace {

std::string env_or_empty(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::string(v) : std::string();
}

// systemd passes several directories separated by ':' when a unit lists several; ours lists one.
std::string first_dir(std::string s) {
  return s.substr(0, s.find(':'));
}

bool merge_by_id(const std::string_view key) {
  return key == "zones" || key == "sensors";
}

const toml::node* id_of(const toml::node& n) {
  const toml::table* t = n.as_table();
  return t != nullptr ? t->get("id") : nullptr;
}

bool same_id(const toml::node* a, const toml::node* b) {
  if (a == nullptr || b == nullptr) return false;
  if (a->is_integer() && b->is_integer()) return *a->value<int64_t>() == *b->value<int64_t>();
  if (a->is_string() && b->is_string()) {
    return *a->value<std::string>() == *b->value<std::string>();
  }
  return false;
}

void merge(toml::table& base, toml::table&& over) {
  for (auto&& [key, node] : over) {
    toml::node* existing = base.get(key.str());
    if (existing != nullptr && existing->is_table() && node.is_table()) {
      merge(*existing->as_table(), std::move(*node.as_table()));
    } else if (existing != nullptr && merge_by_id(key.str()) && existing->is_array() &&
               node.is_array()) {
      toml::array& target = *existing->as_array();
      for (auto&& item : *node.as_array()) {
        auto it = std::find_if(target.begin(), target.end(), [&](const toml::node& old) {
          return same_id(id_of(old), id_of(item));
        });
        if (it != target.end()) {
          target.replace(it, std::move(item));
        } else {
          target.push_back(std::move(item));
        }
      }
    } else {
      base.insert_or_assign(key, std::move(node));
    }
  }
}

Result<toml::table> read_one(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return std::unexpected(text.error());
  return parse_toml(*text, path);
}

}  // namespace

Environment Environment::from_process() {
  return {first_dir(env_or_empty("STATE_DIRECTORY")), first_dir(env_or_empty("LOGS_DIRECTORY")),
          env_or_empty("CREDENTIALS_DIRECTORY"), first_dir(env_or_empty("RUNTIME_DIRECTORY"))};
}

Result<toml::table> read_merged(const LoadOptions& options, std::vector<std::string>& files) {
  auto root = read_one(options.path);
  if (!root) return root;
  files.push_back(options.path);
  std::filesystem::path dir = options.dropin_dir
                                  ? std::filesystem::path(*options.dropin_dir)
                                  : std::filesystem::path(options.path).parent_path() / "conf.d";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return root;  // drop-ins are optional
  std::vector<std::string> dropins;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".toml" && !entry.is_directory()) {
      dropins.push_back(entry.path().string());
    }
  }
  std::sort(dropins.begin(), dropins.end());
  std::vector<std::string> errors;
  for (const auto& path : dropins) {
    auto more = read_one(path);
    if (!more) {
      errors.push_back(more.error().message);
      continue;
    }
    files.push_back(path);
    merge(*root, std::move(*more));
  }
  if (!errors.empty()) {
    std::string joined;
    for (const auto& e : errors)
      joined += (joined.empty() ? "" : "\n") + e;
    return fail(Errc::Invalid, joined);
  }
  return root;
}

Result<DaemonConfig> load_config(const LoadOptions& options) {
  std::vector<std::string> files;
  auto root = read_merged(options, files);
  if (!root) return std::unexpected(root.error());
  ErrorList errors(options.path);
  DaemonConfig config = parse_config(*root, options.env, errors);
  if (!errors.empty()) return fail(Errc::Invalid, errors.joined());
  config.files = std::move(files);
  return config;
}

const char* to_string(BackendKind kind) {
  switch (kind) {
    case BackendKind::Simulator:
      return "simulator";
    case BackendKind::Neato:
      return "neato";
    case BackendKind::Valetudo:
      return "valetudo";
    case BackendKind::NeatoSerial:
      return "neato_serial";
  }
  return "?";
}

std::string describe(const DaemonConfig& c) {
  std::string out;
  out += fmt::format("files: {}\n", fmt::join(c.files, ", "));
  if (c.backend == BackendKind::Simulator) {
    out +=
        fmt::format("backend: simulator, map {} ({}x{}, {} robots), seed {}\n",
                    c.simulator.map_path, c.factory_map->grid.width(), c.factory_map->grid.height(),
                    c.factory_map->robot_count, c.simulator.rates.seed);
    if (c.simulator.adhoc.enabled) {
      out += fmt::format("ad hoc tasks: every {} on average (seed {})\n",
                         format_duration(c.simulator.adhoc.mean_interval), c.simulator.adhoc.seed);
    }
  } else if (c.backend == BackendKind::Valetudo) {
    out += fmt::format("backend: valetudo, {} robots\n", c.valetudo.robots.size());
    for (size_t i = 0; i < c.valetudo.robots.size(); ++i) {
      const ValetudoRobotSettings& r = c.valetudo.robots[i];
      out += fmt::format("  robot {}: {}{}, {} calibration points\n", i + 1, r.url,
                         r.username.empty() ? std::string()
                                            : fmt::format(", basic auth as {} ({}, value redacted)",
                                                          r.username, r.password_ref.describe()),
                         r.calibration.size());
    }
    if (c.factory_map) out += fmt::format("factory map: {}\n", c.factory_map_path);
  } else if (c.backend == BackendKind::NeatoSerial) {
    out += fmt::format("backend: neato_serial, {} robots, watchdog {}\n",
                       c.neato_serial.robots.size(), format_duration(c.neato_serial.watchdog));
    for (size_t i = 0; i < c.neato_serial.robots.size(); ++i) {
      const NeatoSerialRobotSettings& r = c.neato_serial.robots[i];
      out += fmt::format("  robot {}: {}{}\n", i + 1, r.device,
                         r.start ? fmt::format(", starts on base ({}, {})", r.start->x, r.start->y)
                                 : std::string());
    }
    if (c.factory_map) out += fmt::format("factory map: {}\n", c.factory_map_path);
  } else {
    out += fmt::format(
        "backend: neato, beehive {}, vendor {}, auth {} ({})\n", c.neato.beehive_url,
        c.neato.vendor, c.neato.auth == NeatoSettings::Auth::Password ? "password" : "token",
        (c.neato.auth == NeatoSettings::Auth::Password ? c.neato.password_ref : c.neato.token_ref)
                .describe() +
            ", value redacted");
    if (c.factory_map) out += fmt::format("factory map: {}\n", c.factory_map_path);
  }
  out += fmt::format("zones: {}\n", c.zones.size());
  out += fmt::format("strategy: {}, poll every {}, bid timeout {}\n", c.strategy,
                     format_duration(c.poll_interval), format_duration(c.bid_timeout));
  out +=
      c.preempt.enabled
          ? fmt::format("urgent work (priority {} or less) may suspend a task up to {} times{}\n",
                        c.preempt.priority, c.preempt.max_suspensions,
                        c.preempt.min_gain > Duration{0}
                            ? " (a task it would make late, only when that saves " +
                                  format_duration(c.preempt.min_gain) + ")"
                            : std::string())
          : std::string("urgent work never suspends a task\n");
  out += fmt::format("schedule: {} entries; sensors: {}\n", c.schedule.size(), c.sensors.size());
  std::vector<std::string> listen;
  for (const auto& e : c.api.listen)
    listen.push_back(e.to_string());
  out += fmt::format(
      "api: {}{}\n", fmt::join(listen, ", "),
      c.api.socket.empty() ? "" : ", " + Endpoint::unix_socket(c.api.socket).to_string());
  out += fmt::format("state: {} (finished tasks kept {}), logs: {}\n", c.state_dir,
                     format_duration(c.store_retention), c.logs_dir);
  out += fmt::format("send robots home on stop: {}\n", c.send_robots_home_on_stop ? "yes" : "no");
  return out;
}

}  // namespace roboclean::config
