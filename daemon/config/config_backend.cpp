// [backend], [factory], [[schedule]] and [[sensors]].
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "base/files.hpp"
#include "daemon/config/config_sections.hpp"
#include "daemon/config/secrets.hpp"
#include "daemon/config/zones_file.hpp"
#include "neato_serial/console_device.hpp"

namespace roboclean::config {
namespace {

std::shared_ptr<const FactoryMap> load_map(Section& s, std::string_view key,
                                           std::string& path_out) {
  auto path = s.file_path(key);
  if (!path) return nullptr;
  path_out = *path;
  auto text = read_text_file(*path);
  if (!text) {
    s.error(key, text.error().message);
    return nullptr;
  }
  auto map = parse_factory_map(*text, *path);
  if (!map) {
    s.errors().add_line(map.error().message);
    return nullptr;
  }
  return std::make_shared<const FactoryMap>(std::move(*map));
}

void parse_rates(Section& s, sim::SimulatorConfig& r) {
  auto rate = [&](std::string_view key, double& field, double max) {
    if (auto v = s.number(key, 0.0, max)) field = *v;
  };
  rate("drain_per_travel_step", r.drain_per_travel_step, 100);
  rate("drain_per_clean_step", r.drain_per_clean_step, 100);
  rate("charge_per_step", r.charge_per_step, 100);
  rate("low_battery", r.low_battery, 100);
  rate("start_reserve", r.start_reserve, 100);
  rate("bin_capacity", r.bin_capacity, 1e12);
  rate("dust_per_cell", r.dust_per_cell, 1e12);
  rate("dirt_per_hour_per_1000_cells", r.dirt_per_hour_per_1000_cells, 1e12);
  rate("dirt_units", r.dirt_units, 1e12);
  if (auto v = s.integer("seed", 0, INT64_MAX)) r.seed = uint64_t(*v);
}

void parse_spills(Section& sim, DaemonConfig& c) {
  const toml::array* list = sim.table_array("spills");
  if (list == nullptr) return;
  for (size_t i = 0; i < list->size(); ++i) {
    Section s((*list)[i].as_table(), fmt::format("{}.spills[{}]", sim.path(), i), sim.errors());
    SimulatedSpill spill;
    spill.material = s.string("material").value_or("");
    if (spill.material.empty()) s.error("material", "missing (e.g. \"peanut_flour\")");
    if (auto v = s.number("units", 0.001, 1e6)) spill.units = *v;
    const toml::node* rect = s.node("rect");
    if (rect == nullptr) {
      s.error("rect", "missing (rect = [X, Y, X1, Y1])");
    } else if (auto r = rect_value(*rect); !r) {
      s.error_at(*rect, "rect", r.error());
    } else {
      spill.rect = *r;
      const Grid* grid = c.factory_map ? &c.factory_map->grid : nullptr;
      if (grid && (spill.rect.x1 > grid->width() || spill.rect.y1 > grid->height())) {
        s.error_at(*rect, "rect",
                   fmt::format("outside the {}x{} map", grid->width(), grid->height()));
      }
    }
    s.reject_unknown();
    c.simulator.spills.push_back(std::move(spill));
  }
}

void parse_simulator(Section s, DaemonConfig& c) {
  if (!s.present()) {
    s.error("map", "missing: [backend.simulator] with map = \"...\" is required");
    return;
  }
  if (!s.has("map")) s.error("map", "missing (the factory map file is required)");
  c.factory_map = load_map(s, "map", c.simulator.map_path);
  c.factory_map_path = c.simulator.map_path;
  parse_rates(s, c.simulator.rates);
  c.simulator.step_period = s.duration("step_period", Duration{1});
  if (const toml::table* t = s.subtable("adhoc")) {
    Section a(t, s.key_path("adhoc"), s.errors());
    AdhocGenerator& g = c.simulator.adhoc;
    g.enabled = a.boolean("enabled").value_or(true);
    if (auto v = a.duration("mean_interval", Duration{10})) g.mean_interval = *v;
    if (auto v = a.integer("seed", 0, INT64_MAX)) g.seed = uint64_t(*v);
    if (auto v = a.integer("priority", 0, 1000)) g.priority = int32_t(*v);
    if (auto v = a.duration("deadline")) g.deadline = *v;
    a.reject_unknown();
  }
  parse_spills(s, c);
  s.reject_unknown();
}

void check_url(Section& s, std::string_view key, const std::string& url) {
  if (!url.empty() && !url.starts_with("https://")) s.error(key, "must be an https:// URL");
}

void parse_neato(Section s, const Environment& env, DaemonConfig& c) {
  NeatoSettings& n = c.neato;
  if (auto v = s.string("beehive_url")) n.beehive_url = *v;
  if (auto v = s.string("nucleo_url")) n.nucleo_url = *v;
  check_url(s, "beehive_url", n.beehive_url);
  check_url(s, "nucleo_url", n.nucleo_url);
  if (auto v = s.string("vendor")) n.vendor = *v;
  auto auth = s.choice("auth", {"password", "token"}).value_or("password");
  n.auth = auth == "token" ? NeatoSettings::Auth::Token : NeatoSettings::Auth::Password;
  n.email = s.string("email").value_or("");
  n.password_ref = secret_ref(s, "password", n.auth == NeatoSettings::Auth::Password);
  n.token_ref = secret_ref(s, "token", n.auth == NeatoSettings::Auth::Token);
  if (n.auth == NeatoSettings::Auth::Password && n.email.empty()) {
    s.error("email", "missing (auth = \"password\" needs the account's e-mail)");
  }
  n.password = resolve(s, "password", n.password_ref, env);
  n.token = resolve(s, "token", n.token_ref, env);
  n.ca_file = s.file_path("ca_file").value_or("");
  n.pinned_public_key = s.string("pinned_public_key").value_or("");
  n.robots = s.strings("robots").value_or(std::vector<std::string>{});
  if (n.robots.empty()) {
    s.error("robots", "missing: the robots' serials, in the order of their bases on factory.map");
  }
  n.create_boundaries = s.boolean("create_boundaries").value_or(false);
  if (const toml::array* zones = s.table_array("zones")) {
    for (size_t i = 0; i < zones->size(); ++i) {
      Section z((*zones)[i].as_table(), fmt::format("{}.zones[{}]", s.path(), i), s.errors());
      neato::ZoneBinding b;
      b.zone = z.integer("zone", 0, INT64_MAX).value_or(0);
      b.serial = z.string("serial").value_or("");
      b.map_id = z.string("map_id").value_or("");
      b.boundary_id = z.string("boundary_id").value_or("");
      for (const char* key : {"zone", "serial", "map_id", "boundary_id"}) {
        if (!z.has(key)) z.error(key, "missing");
      }
      z.reject_unknown();
      n.zones.push_back(std::move(b));
    }
  }
  s.reject_unknown();
}

// One [[backend.valetudo.robots]] entry's calibration: [[cell x, cell y, robot x, robot y], ...].
std::vector<valetudo::CalibrationPoint> parse_calibration(Section& s) {
  std::vector<valetudo::CalibrationPoint> points;
  const toml::node* node = s.node("calibration");
  if (node == nullptr) {
    s.error("calibration",
            "missing: three or more [grid x, grid y, robot x cm, robot y cm] "
            "(roboclean valetudo calibrate prints the robot's side)");
    return points;
  }
  const toml::array* list = node->as_array();
  if (list == nullptr) {
    s.error_at(*node, "calibration", "must be an array of [grid x, grid y, robot x, robot y]");
    return points;
  }
  for (size_t i = 0; i < list->size(); ++i) {
    const toml::array* p = (*list)[i].as_array();
    const bool ok = p != nullptr && p->size() == 4 && (*p)[0].is_integer() &&
                    (*p)[1].is_integer() && (*p)[2].is_number() && (*p)[3].is_number();
    if (!ok) {
      s.error_at((*list)[i], fmt::format("calibration[{}]", i),
                 "must be [grid x, grid y, robot x, robot y]: two cells (integers), two cm");
      continue;
    }
    auto num = [&](size_t k) { return (*p)[k].value<double>().value_or(0); };
    points.push_back({{int32_t((*p)[0].value<int64_t>().value_or(0)),
                       int32_t((*p)[1].value<int64_t>().value_or(0))},
                      {num(2), num(3)}});
  }
  if (points.size() == list->size()) {
    if (auto fit = valetudo::Calibration::fit(points); !fit)
      s.error_at(*node, "calibration", fit.error().message);
  }
  return points;
}

void parse_valetudo(Section s, const Environment& env, DaemonConfig& c) {
  const toml::array* list = s.table_array("robots");
  if (list == nullptr || list->empty()) {
    s.error("robots",
            "missing: one [[backend.valetudo.robots]] per robot, in the order of "
            "their bases on factory.map");
  }
  for (size_t i = 0; list != nullptr && i < list->size(); ++i) {
    Section r((*list)[i].as_table(), fmt::format("{}.robots[{}]", s.path(), i), s.errors());
    ValetudoRobotSettings v;
    v.url = r.string("url").value_or("");
    if (v.url.empty()) {
      r.error("url", "missing (the robot's address, e.g. \"http://10.20.0.51\")");
    } else if (!v.url.starts_with("http://") && !v.url.starts_with("https://")) {
      r.error("url", "must be an http:// URL (Valetudo serves plain HTTP on the LAN)");
    }
    v.username = r.string("username").value_or("");
    v.password_ref = secret_ref(r, "password", false);
    v.password = resolve(r, "password", v.password_ref, env);
    if (!v.password.empty() && v.username.empty())
      r.error("username", "missing: a password is set for basic auth");
    v.calibration = parse_calibration(r);
    v.map_id = r.string("map_id").value_or("");
    r.reject_unknown();
    c.valetudo.robots.push_back(std::move(v));
  }
  if (auto d = s.duration("pose_interval", Duration{100})) c.valetudo.pose_interval = *d;
  c.valetudo.follow_state = s.boolean("follow_state").value_or(true);
  s.reject_unknown();
}

void parse_neato_serial(Section s, DaemonConfig& c) {
  const toml::array* list = s.table_array("robots");
  if (list == nullptr || list->empty()) {
    s.error("robots",
            "missing: one [[backend.neato_serial.robots]] per robot, with its device "
            "(/dev/serial/by-id/... or usb:2108[:PRODUCT])");
  }
  for (size_t i = 0; list != nullptr && i < list->size(); ++i) {
    Section r((*list)[i].as_table(), fmt::format("{}.robots[{}]", s.path(), i), s.errors());
    NeatoSerialRobotSettings v;
    v.device = r.string("device").value_or("");
    if (v.device.empty()) {
      r.error("device", "missing (e.g. \"/dev/serial/by-id/usb-Neato_Robotics_...-if00\")");
    } else if (auto d = neato_serial::ConsoleDevice::parse(v.device); !d) {
      r.error("device", d.error().message);
    }
    if (const toml::node* n = r.node("start")) {
      const toml::array* a = n->as_array();
      if (a == nullptr || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer()) {
        r.error_at(*n, "start", "must be [x, y]: its base cell on factory.map");
      } else {
        v.start = Cell{int32_t((*a)[0].value<int64_t>().value_or(0)),
                       int32_t((*a)[1].value<int64_t>().value_or(0))};
      }
    }
    r.reject_unknown();
    c.neato_serial.robots.push_back(std::move(v));
  }
  if (auto d = s.duration("watchdog", Duration{1'000})) c.neato_serial.watchdog = *d;
  s.reject_unknown();
}

// Robots a real backend drives (each at its base on factory.map, in order).
size_t configured_robots(const DaemonConfig& c) {
  switch (c.backend) {
    case BackendKind::Valetudo:
      return c.valetudo.robots.size();
    case BackendKind::NeatoSerial:
      return c.neato_serial.robots.size();
    default:
      return c.neato.robots.size();
  }
}

}  // namespace

SecretRef secret_ref(Section& s, const std::string& base, bool required) {
  SecretRef ref;
  ref.credential = s.string(base + "_credential").value_or("");
  ref.file = s.file_path(base + "_file").value_or("");
  if (!ref.credential.empty() && !ref.file.empty()) {
    s.error(base + "_file", fmt::format("give {0}_credential or {0}_file, not both", base));
  } else if (required && ref.credential.empty() && ref.file.empty()) {
    s.error(base + "_credential",
            fmt::format("missing: {0}_credential (systemd credential name) or {0}_file", base));
  }
  return ref;
}

Secret resolve(Section& s, const std::string& base, const SecretRef& ref, const Environment& env) {
  if (ref.credential.empty() && ref.file.empty()) return {};
  auto secret = read_secret(ref, env.credentials_directory);
  if (!secret) {
    s.error(base + (ref.credential.empty() ? "_file" : "_credential"), secret.error().message);
    return {};
  }
  return *secret;
}

void parse_backend(Section s, const Environment& env, DaemonConfig& c) {
  const std::string kind =
      s.choice("kind", {"simulator", "neato", "valetudo", "neato_serial"}).value_or("simulator");
  c.backend = kind == "neato"          ? BackendKind::Neato
              : kind == "valetudo"     ? BackendKind::Valetudo
              : kind == "neato_serial" ? BackendKind::NeatoSerial
                                       : BackendKind::Simulator;
  // Exactly the kind's own table; another kind's table is a mistake worth naming.
  for (const char* other : {"simulator", "neato", "valetudo", "neato_serial"}) {
    const toml::table* t = s.subtable(other);
    if (other == kind) {
      Section own(t, s.key_path(other), s.errors());
      if (c.backend == BackendKind::Simulator) parse_simulator(std::move(own), c);
      if (c.backend == BackendKind::Neato) parse_neato(std::move(own), env, c);
      if (c.backend == BackendKind::Valetudo) parse_valetudo(std::move(own), env, c);
      if (c.backend == BackendKind::NeatoSerial) parse_neato_serial(std::move(own), c);
    } else if (t != nullptr) {
      s.error(other, fmt::format("set, but backend.kind is \"{}\"", kind));
    }
  }
  s.reject_unknown();
}

void parse_factory(Section s, DaemonConfig& c) {
  if (s.has("map")) {
    if (c.backend == BackendKind::Simulator) {
      s.error("map",
              "the simulator's map is backend.simulator.map; factory.map is for real "
              "robots");
      s.node("map");
    } else {
      c.factory_map = load_map(s, "map", c.factory_map_path);
      size_t bases = c.factory_map ? c.factory_map->grid.bases().size() : 0;
      if (c.factory_map && configured_robots(c) > bases) {
        s.error("map", fmt::format("{} robots are configured but the map has {} bases",
                                   configured_robots(c), bases));
      }
      for (size_t i = 0; c.factory_map && i < c.neato_serial.robots.size(); ++i) {
        const auto& start = c.neato_serial.robots[i].start;
        const auto& all = c.factory_map->grid.bases();
        if (start && std::find(all.begin(), all.end(), *start) == all.end())
          s.error("map", fmt::format("backend.neato_serial.robots[{}].start ({}, {}) is not a base "
                                     "(B) on this map",
                                     i, start->x, start->y));
      }
    }
  } else if (c.backend != BackendKind::Simulator) {
    s.error("map", "missing: real robots bid with estimates from the factory map");
  }
  if (auto path = s.file_path("zones_file")) {
    auto text = read_text_file(*path);
    if (!text) {
      s.error("zones_file", text.error().message);
    } else if (auto doc = parse_toml(*text, *path); !doc) {
      s.errors().add_line(doc.error().message);
    } else {
      reject_unknown_keys(*doc, {"zones"}, "", s.errors());
      c.zones = parse_zones(*doc, c.factory_map ? &c.factory_map->grid : nullptr, s.errors());
    }
  }
  s.reject_unknown();
}

void parse_schedule(Section& top, DaemonConfig& c) {
  const toml::array* list = top.table_array("schedule");
  if (list == nullptr) return;
  for (size_t i = 0; i < list->size(); ++i) {
    Section s((*list)[i].as_table(), fmt::format("schedule[{}]", i), top.errors());
    ScheduleEntry e;
    if (const toml::node* z = s.node("zone")) {
      if (z->is_integer()) {
        e.zone = std::to_string(*z->value<int64_t>());
      } else if (z->is_string()) {
        e.zone = *z->value<std::string>();
      } else {
        s.error("zone", "must be a zone id, name or alias");
      }
      if (!e.zone.empty() && find_zone(c.zones, e.zone) == nullptr) {
        s.error("zone", fmt::format("no zone \"{}\" (by id, name or alias)", e.zone));
      }
    } else {
      s.error("zone", "missing");
    }
    if (auto times = s.strings("at")) {
      for (const auto& t : *times) {
        if (auto m = parse_time_of_day(t)) {
          e.minutes.push_back(*m);
        } else {
          s.error("at", fmt::format("\"{}\" is not a time of day HH:MM", t));
        }
      }
      if (times->empty()) s.error("at", "needs at least one time of day");
    } else if (!s.has("at")) {
      s.error("at", "missing (times of day such as [\"06:00\", \"14:00\"])");
    }
    if (auto v = s.duration("deadline")) e.deadline = *v;
    if (auto v = s.integer("priority", 0, 1000)) e.priority = int32_t(*v);
    s.reject_unknown();
    c.schedule.push_back(std::move(e));
  }
}

void parse_sensors(Section& top, DaemonConfig& c) {
  using nir::SensorTransport;
  const toml::array* list = top.table_array("sensors");
  if (list == nullptr) return;
  std::set<std::string> ids;
  for (size_t i = 0; i < list->size(); ++i) {
    Section s((*list)[i].as_table(), fmt::format("sensors[{}]", i), top.errors());
    nir::AllergenSensorConfig e;
    e.name = s.string("id").value_or("");
    if (e.name.empty()) s.error("id", "missing (a name for the sensor)");
    if (!e.name.empty() && !ids.insert(e.name).second) s.error("id", "duplicate sensor id");
    if (auto word = s.string("transport")) {
      auto transport = nir::parse_sensor_transport(*word);
      if (transport) {
        e.transport = *transport;
      } else {
        s.error("transport", transport.error().message);
      }
    } else if (!s.has("transport")) {
      s.error("transport", "missing (ble, rfcomm, serial, unix or emulated)");
    }
    const bool emulated = e.transport == SensorTransport::Emulated;
    if (emulated && c.backend != BackendKind::Simulator) {
      s.error("transport",
              "\"emulated\" sensors ride on simulated robots: backend.kind must be "
              "\"simulator\"");
    }
    e.address = s.string("address").value_or("");
    if (e.address.empty() && !emulated) {
      s.error("address", "missing (MAC address, serial device or socket path)");
    }
    if (auto ch = s.integer("rfcomm_channel", 1, 30)) e.rfcomm_channel = int(*ch);
    if (auto r = s.integer("robot", 1, 10'000)) {
      e.robot = RobotId(*r);
      if (c.factory_map && *r > c.factory_map->robot_count) {
        s.error("robot", fmt::format("robot {} is not on the map ({} robots)", *r,
                                     c.factory_map->robot_count));
      }
    }
    if (auto z = s.integer("zone", 0, INT64_MAX)) {
      e.zone = *z;
      if (find_zone(c.zones, std::to_string(*z)) == nullptr) {
        s.error("zone", fmt::format("no zone {}", *z));
      }
    }
    if (!s.has("robot") && !s.has("zone")) {
      s.error("robot", "give the robot that carries the sensor or the zone it watches");
    } else if (s.has("robot") && s.has("zone")) {
      s.error("zone", "give robot or zone, not both");
    } else if (emulated && !s.has("robot")) {
      s.error("zone", "an emulated sensor rides on a simulated robot: give robot, not zone");
    }
    if (auto m = s.file_path("model")) {
      e.model_path = *m;
      std::error_code ec;
      if (!std::filesystem::is_regular_file(*m, ec)) {
        s.error("model", fmt::format("{}: no such file", *m));
      }
    } else if (!s.has("model")) {
      s.error("model", "missing (the allergen classifier model file)");
    }
    e.priority = int32_t(s.integer("priority", 0, 1000).value_or(0));
    e.deadline = s.duration("deadline").value_or(Duration(900'000));
    if (auto v = s.integer("consecutive", 1, 100)) e.consecutive = int(*v);
    if (auto v = s.strings("allergens")) {
      if (v->empty()) s.error("allergens", "needs at least one material the model knows");
      e.allergens = {v->begin(), v->end()};
    }
    if (auto v = s.number("min_score", 0.0, 1.0)) e.min_score = *v;
    if (auto v = s.duration("scan_interval", Duration{10})) e.scan_interval = *v;
    if (auto v = s.duration("warm_up", Duration{0})) e.warm_up = *v;
    if (auto v = s.duration("drift_check", Duration{0})) {
      e.white_check.drift_check_interval = *v;
    }
    if (auto w = s.choice("white_tile", {"base", "none"})) {
      e.white_tile_on_base = *w == "base";
      if (e.white_tile_on_base && !e.robot) s.error("white_tile", "\"base\" needs robot = N");
    } else {
      e.white_tile_on_base = e.robot.has_value();
    }
    if (auto d = s.file_path("emulator_library")) e.emulator_library = *d;
    if (auto v = s.number("emulator_noise", 0.0, 0.1)) e.emulator_noise = *v;
    if (auto v = s.integer("emulator_seed", 0, INT64_MAX)) e.emulator_seed = uint64_t(*v);
    if (!emulated) {
      for (const char* key : {"emulator_library", "emulator_noise", "emulator_seed"}) {
        if (s.has(key)) s.error(key, "only for transport = \"emulated\"");
      }
    }
    s.reject_unknown();
    c.sensors.push_back(std::move(e));
  }
}

}  // namespace roboclean::config
