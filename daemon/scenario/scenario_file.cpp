#include <fmt/format.h>

#include <charconv>
#include <filesystem>
#include <tuple>

#include "base/files.hpp"
#include "base/time.hpp"
#include "daemon/config/step_period.hpp"
#include "daemon/config/toml_errors.hpp"
#include "daemon/config/zones_file.hpp"
#include "daemon/scenario/scenario.hpp"

namespace roboclean::scenario {
namespace {

using config::ErrorList;

const char* const kFaultNames[] = {"offline",   "online",      "bin_full",
                                   "empty_bin", "battery_low", "dirt"};

// "HH:MM" or "HH:MM:SS" -> seconds after midnight.
std::optional<int64_t> parse_clock(std::string_view text) {
  int h = 0, m = 0, s = 0;
  auto number = [&](std::string_view part, int& out) {
    auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), out);
    return ec == std::errc{} && end == part.data() + part.size() && !part.empty();
  };
  size_t c1 = text.find(':');
  if (c1 == std::string_view::npos) return std::nullopt;
  size_t c2 = text.find(':', c1 + 1);
  std::string_view hh = text.substr(0, c1);
  std::string_view mm = text.substr(c1 + 1, c2 == std::string_view::npos ? c2 : c2 - c1 - 1);
  if (!number(hh, h) || !number(mm, m) || m > 59 || h < 0 || m < 0) return std::nullopt;
  if (c2 != std::string_view::npos && (!number(text.substr(c2 + 1), s) || s > 59 || s < 0)) {
    return std::nullopt;
  }
  return int64_t(h) * 3600 + m * 60 + s;
}

std::optional<int64_t> read_clock(const toml::table& t, std::string_view key, std::string_view path,
                                  ErrorList& errors) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return std::nullopt;
  if (auto s = n->value<std::string>(); s && n->is_string()) {
    if (auto v = parse_clock(*s)) return *v;
  }
  errors.add(*n, fmt::format("{}{}{}", path, path.empty() ? "" : ".", key),
             "must be a time of day \"HH:MM\" or \"HH:MM:SS\"");
  return std::nullopt;
}

void parse_tasks(const toml::table& root, const Scenario& s, ErrorList& errors,
                 std::vector<ScenarioTask>& out) {
  const toml::array* tasks = root["tasks"].as_array();
  if (root.get("tasks") != nullptr && tasks == nullptr) {
    errors.add(*root.get("tasks"), "tasks", "must be an array of tables ([[tasks]])");
    return;
  }
  if (tasks == nullptr) return;
  for (size_t i = 0; i < tasks->size(); ++i) {
    std::string path = fmt::format("tasks[{}]", i);
    const toml::table* t = (*tasks)[i].as_table();
    if (t == nullptr) {
      errors.add((*tasks)[i], path, "must be a table");
      continue;
    }
    config::reject_unknown_keys(*t, {"id", "zone", "deadline", "priority", "at"}, path, errors);
    ScenarioTask task;
    auto id = config::read_int(*t, "id", path, errors);
    auto zone = config::read_int(*t, "zone", path, errors);
    auto priority = config::read_int(*t, "priority", path, errors, false);
    auto at = config::read_int(*t, "at", path, errors, false);
    // A deadline is a time of day, or a number of steps after the start.
    std::optional<int64_t> deadline;
    if (const toml::node* d = t->get("deadline"); d != nullptr && d->is_integer()) {
      deadline = *d->value<int64_t>();
    } else if (auto clock = read_clock(*t, "deadline", path, errors)) {
      int64_t seconds = *clock - s.start_seconds;
      if (seconds < 0) seconds += 24 * 3600;  // before the start: the next day
      deadline = config::scenario_step_at(seconds, s.seconds_per_step);
    } else if (t->get("deadline") == nullptr) {
      errors.add(*t, path + ".deadline", "missing (a time of day \"HH:MM\" or a step number)");
    }
    if (zone && std::none_of(s.zones.begin(), s.zones.end(),
                             [&](const Zone& z) { return z.id == *zone; })) {
      errors.add(*t->get("zone"), path + ".zone", fmt::format("no zone with id {}", *zone));
      zone.reset();
    }
    if (at && *at < 0) {
      errors.add(*t->get("at"), path + ".at", "must not be negative");
      at.reset();
    }
    if (!id || !zone || !deadline) continue;
    task.id = *id;
    task.zone = *zone;
    task.deadline_step = *deadline;
    task.priority = int32_t(priority.value_or(1));
    task.at = at.value_or(0);
    out.push_back(task);
  }
}

void parse_faults(const toml::table& root, const Scenario& s, ErrorList& errors,
                  std::vector<Fault>& out) {
  const toml::array* faults = root["faults"].as_array();
  if (faults == nullptr) return;
  for (size_t i = 0; i < faults->size(); ++i) {
    std::string path = fmt::format("faults[{}]", i);
    const toml::table* t = (*faults)[i].as_table();
    if (t == nullptr) {
      errors.add((*faults)[i], path, "must be a table");
      continue;
    }
    config::reject_unknown_keys(*t, {"at", "robot", "kind", "charge", "rect", "material"}, path,
                                errors);
    auto at = config::read_int(*t, "at", path, errors);
    auto robot = config::read_int(*t, "robot", path, errors, false);
    auto kind = config::read_string(*t, "kind", path, errors);
    Fault f;
    bool ok = at.has_value() && kind.has_value();
    if (kind) {
      auto it = std::find(std::begin(kFaultNames), std::end(kFaultNames), *kind);
      if (it == std::end(kFaultNames)) {
        errors.add(*t->get("kind"), path + ".kind",
                   "must be one of offline, online, bin_full, empty_bin, battery_low, dirt");
        ok = false;
      } else {
        f.kind = FaultKind(it - std::begin(kFaultNames));
      }
    }
    if (ok && f.kind != FaultKind::Dirt && (!robot || *robot < 1 || *robot > s.map.robot_count)) {
      errors.add(robot ? *t->get("robot") : static_cast<const toml::node&>(*t), path + ".robot",
                 fmt::format("must name a robot 1..{}", s.map.robot_count));
      ok = false;
    }
    if (const toml::node* c = t->get("charge")) {
      if (auto v = c->value<double>()) f.charge = *v;
    }
    if (ok && f.kind == FaultKind::Dirt) {
      if (const toml::node* rect = t->get("rect"); rect == nullptr) {
        errors.add(*t, path + ".rect", "dirt needs rect = [X, Y, X1, Y1]");
        ok = false;
      } else if (auto r = config::rect_value(*rect); !r) {
        errors.add(*rect, path + ".rect", r.error());
        ok = false;
      } else {
        f.area = *r;
      }
      f.material = config::read_string(*t, "material", path, errors, false).value_or("dust");
    }
    if (!ok) continue;
    f.at = *at;
    f.robot = RobotId(robot.value_or(0));
    out.push_back(f);
  }
}

}  // namespace

const char* to_string(FaultKind kind) {
  return kFaultNames[size_t(kind)];
}

Result<Scenario> load_scenario(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return std::unexpected(text.error());
  auto parsed = config::parse_toml(*text, path);
  if (!parsed) return std::unexpected(parsed.error());
  const toml::table& root = *parsed;
  ErrorList errors(path);
  config::reject_unknown_keys(
      root,
      {"name", "map", "zones_file", "strategy", "seed", "start", "seconds_per_step", "tie_break",
       "preempt", "preempt_priority", "max_suspensions", "preempt_min_gain",
       "dirt_per_hour_per_1000_cells", "zones", "tasks", "faults"},
      "", errors);
  Scenario s;
  s.name = config::read_string(root, "name", "", errors, false)
               .value_or(std::filesystem::path(path).stem().string());
  auto base = std::filesystem::path(path).parent_path();
  auto map_name = config::read_string(root, "map", "", errors);
  if (!map_name) return fail(Errc::Invalid, errors.joined());
  auto map_path = (base / *map_name).string();
  auto map_text = read_text_file(map_path);
  if (!map_text) {
    errors.add(*root.get("map"), "map", map_text.error().message);
    return fail(Errc::Invalid, errors.joined());
  }
  auto map = parse_factory_map(*map_text, map_path);
  if (!map) {
    errors.add(*root.get("map"), "map", map.error().message);
    return fail(Errc::Invalid, errors.joined());
  }
  s.map = std::move(*map);
  s.strategy = config::read_string(root, "strategy", "", errors, false).value_or(kDefaultStrategy);
  if (auto made = make_strategy(s.strategy); !made) {
    errors.add(*root.get("strategy"), "strategy", made.error().message);
  }
  s.seed = uint64_t(config::read_int(root, "seed", "", errors, false).value_or(1));
  s.seconds_per_step = config::read_int(root, "seconds_per_step", "", errors, false).value_or(1);
  if (s.seconds_per_step < 1) {
    errors.add(*root.get("seconds_per_step"), "seconds_per_step", "must be at least 1");
    s.seconds_per_step = 1;
  }
  s.start_seconds = read_clock(root, "start", "", errors).value_or(0);
  if (auto tie = config::read_string(root, "tie_break", "", errors, false)) {
    if (*tie == "random") {
      s.tie_break = TieBreak::Random;
    } else if (*tie != "lowest_id") {
      errors.add(*root.get("tie_break"), "tie_break", "must be \"lowest_id\" or \"random\"");
    }
  }
  if (auto p = config::read_string(root, "preempt", "", errors, false)) {
    if (*p != "urgent" && *p != "never") {
      errors.add(*root.get("preempt"), "preempt", "must be \"urgent\" or \"never\"");
    }
    s.preempt.enabled = *p != "never";
  }
  for (auto [key, max, field] : {std::tuple{"preempt_priority", 1000, &s.preempt.priority},
                                 std::tuple{"max_suspensions", 100, &s.preempt.max_suspensions}}) {
    auto v = config::read_int(root, key, "", errors, false);
    if (v && (*v < 0 || *v > max)) {
      errors.add(*root.get(key), key, fmt::format("must be from 0 to {}", max));
    } else if (v) {
      *field = int32_t(*v);
    }
  }
  if (auto g = config::read_string(root, "preempt_min_gain", "", errors, false)) {
    if (auto d = parse_duration(*g)) {
      s.preempt.min_gain = *d;
    } else {
      errors.add(*root.get("preempt_min_gain"), "preempt_min_gain",
                 "must be a duration such as \"90s\" or \"10m\"");
    }
  }
  s.simulator.seed = s.seed;
  s.simulator.dirt_per_hour_per_1000_cells = 0;
  if (const toml::node* d = root.get("dirt_per_hour_per_1000_cells")) {
    s.simulator.dirt_per_hour_per_1000_cells = d->value<double>().value_or(0);
  }
  if (auto zones_file = config::read_string(root, "zones_file", "", errors, false)) {
    auto zones = config::load_zones_file((base / *zones_file).string(), &s.map.grid);
    if (!zones) {
      errors.add(*root.get("zones_file"), "zones_file", zones.error().message);
    } else {
      s.zones = std::move(*zones);
    }
  }
  for (Zone& z : config::parse_zones(root, &s.map.grid, errors))
    s.zones.push_back(std::move(z));
  parse_tasks(root, s, errors, s.tasks);
  parse_faults(root, s, errors, s.faults);
  if (!errors.empty()) return fail(Errc::Invalid, errors.joined());
  return s;
}

}  // namespace roboclean::scenario
