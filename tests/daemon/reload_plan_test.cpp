// plan_reload: which changes a SIGHUP applies and which wait for a restart, by the one table;
// and a walk over every field of DaemonConfig that fails when a field escapes the table.
#include "daemon/service/reload_plan.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>
#include <tuple>
#include <type_traits>

#include "daemon/config/config_load.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;
using namespace roboclean;
using namespace roboclean::config;
using roboclean::service::Apply;
using roboclean::service::keep_restart_settings;
using roboclean::service::plan_reload;
using roboclean::service::reload_table;
using roboclean::service::ReloadPlan;

std::shared_ptr<const FactoryMap> map_with(CellKind corner) {
  std::vector<CellKind> cells(16, CellKind::Empty);
  cells[0] = CellKind::Base;
  cells[15] = corner;
  return std::make_shared<const FactoryMap>(FactoryMap{Grid(4, 4, cells), 1, 1000});
}

nir::AllergenSensorConfig sensor() {
  nir::AllergenSensorConfig s;
  s.name = "s1";
  s.robot = RobotId(1);
  s.model_path = "/etc/roboclean/allergen-model.json";
  return s;
}

DaemonConfig sim_config() {
  DaemonConfig c;
  c.files = {"/etc/roboclean/roboclean.toml"};
  c.simulator.map_path = "/etc/roboclean/factory.map";
  c.factory_map_path = c.simulator.map_path;
  c.factory_map = map_with(CellKind::Empty);
  c.zones = {Zone{1, "Mixing", {"mixer"}, Rect{0, 0, 2, 2}}};
  c.schedule = {ScheduleEntry{"Mixing", {6 * 60}, Duration{7'200'000}, 2}};
  c.sensors = {sensor()};
  c.state_dir = "/var/lib/roboclean";
  c.logs_dir = "/var/log/roboclean";
  c.api.token_file = c.state_dir + "/api-token";
  return c;
}

DaemonConfig neato_config() {
  DaemonConfig c = sim_config();
  c.backend = BackendKind::Neato;
  c.simulator = {};
  c.factory_map_path = "/etc/roboclean/factory-estimates.map";
  c.neato.email = "ops@example.com";
  c.neato.password_ref.credential = "neato-password";
  c.neato.password = Secret("hunter2");
  c.neato.robots = {"OPS01234-ABCDEF"};
  return c;
}

DaemonConfig valetudo_config() {
  DaemonConfig c = neato_config();
  c.backend = BackendKind::Valetudo;
  c.neato = {};
  ValetudoRobotSettings r;
  r.url = "http://10.20.0.51";
  r.calibration = {{{0, 0}, {100, 100}}, {{3, 0}, {250, 100}}, {{0, 3}, {100, 250}}};
  c.valetudo.robots = {r};
  return c;
}

DaemonConfig neato_serial_config() {
  DaemonConfig c = valetudo_config();
  c.backend = BackendKind::NeatoSerial;
  c.valetudo = {};
  c.neato_serial.robots = {{"/dev/serial/by-id/usb-Neato_Robotics-if00", Cell{3, 7}}};
  return c;
}

bool is_restart(std::string_view key) {
  for (const auto& s : reload_table()) {
    if (s.key == key) return s.apply == Apply::Restart;
  }
  ADD_FAILURE() << key << " is not in the table";
  return false;
}

// --- Every field, by structured bindings ------------------------------------------------------
// Each fields() below binds every member of its struct, so it stops compiling when a member is
// added or removed: whoever adds one must come here, and the walk then fails until the table
// compares the new member. Structs compared whole by a defaulted operator== (Zone,
// ScheduleEntry, SimulatedSpill, ZoneBinding) need no binding: a new member is compared anyway.

auto fields(SecretRef& r) {
  auto& [credential, file] = r;
  return std::tie(credential, file);
}

auto fields(AdhocGenerator& a) {
  auto& [enabled, mean_interval, seed, priority, deadline] = a;
  return std::tie(enabled, mean_interval, seed, priority, deadline);
}

auto fields(sim::SimulatorConfig& r) {
  auto& [drain_travel, drain_clean, charge, low_battery, start_reserve, bin_capacity, dust_per_cell,
         dirt_rate, dirt_units, seed] = r;
  return std::tie(drain_travel, drain_clean, charge, low_battery, start_reserve, bin_capacity,
                  dust_per_cell, dirt_rate, dirt_units, seed);
}

auto fields(SimulatorSettings& s) {
  auto& [map_path, rates, step_period, adhoc, spills] = s;
  return std::tie(map_path, rates, step_period, adhoc, spills);
}

auto fields(NeatoSettings& n) {
  auto& [beehive_url, nucleo_url, vendor, auth, email, password_ref, token_ref, password, token,
         ca_file, pinned_public_key, robots, zones, create_boundaries] = n;
  return std::tie(beehive_url, nucleo_url, vendor, auth, email, password_ref, token_ref, password,
                  token, ca_file, pinned_public_key, robots, zones, create_boundaries);
}

auto fields(ValetudoRobotSettings& r) {
  auto& [url, username, password_ref, password, calibration, map_id] = r;
  return std::tie(url, username, password_ref, password, calibration, map_id);
}

auto fields(ValetudoSettings& v) {
  auto& [robots, pose_interval, follow_state] = v;
  return std::tie(robots, pose_interval, follow_state);
}

auto fields(NeatoSerialRobotSettings& r) {
  auto& [device, start] = r;
  return std::tie(device, start);
}

auto fields(NeatoSerialSettings& n) {
  auto& [robots, watchdog] = n;
  return std::tie(robots, watchdog);
}

auto fields(ApiSettings& a) {
  auto& [listen, socket, token_file, static_dir, allow_remote, allowed_hosts, max_event_streams] =
      a;
  return std::tie(listen, socket, token_file, static_dir, allow_remote, allowed_hosts,
                  max_event_streams);
}

auto fields(mqtt::BrokerAddress& b) {
  auto& [host, port, tls] = b;
  return std::tie(host, port, tls);
}

auto fields(MqttSettings& m) {
  auto& [enabled, broker_url, broker, client_id, username, password_ref, password, ca_file,
         cert_file, key_file, topic_prefix, discovery_prefix, keepalive, allow_plaintext] = m;
  return std::tie(enabled, broker_url, broker, client_id, username, password_ref, password, ca_file,
                  cert_file, key_file, topic_prefix, discovery_prefix, keepalive, allow_plaintext);
}

auto fields(LogSettings& l) {
  auto& [level, components] = l;
  return std::tie(level, components);
}

auto fields(nir::AllergenSensorConfig& s) {
  [[maybe_unused]] auto& [name, transport, address, rfcomm_channel, robot, zone, model_path,
                          consecutive, allergens, min_score, priority, deadline, scan_interval,
                          link, references, white_check, quality, backoff, warm_up, white_tile,
                          white_tile_on_base, emulator_library, emulator_noise, emulator_seed] = s;
  // Left out: link, references, quality, backoff, white_tile and white_check (but for its
  // interval) are set by code; [[sensors]] has no key for them (config_backend.cpp), so a
  // reload cannot change them.
  return std::tie(name, transport, address, rfcomm_channel, robot, zone, model_path, consecutive,
                  allergens, min_score, priority, deadline, scan_interval, warm_up,
                  white_check.drift_check_interval, white_tile_on_base, emulator_library,
                  emulator_noise, emulator_seed);
}

auto fields(SpeechMicrophone& m) {
  auto& [id, device, file, zone, robot] = m;
  return std::tie(id, device, file, zone, robot);
}

auto fields(SpeechSettings& s) {
  auto& [enabled, wake_phrase, wake_threshold, confidence, adaptation, voice, reply_device,
         reply_file, reply_text_file, microphones] = s;
  return std::tie(enabled, wake_phrase, wake_threshold, confidence, adaptation, voice, reply_device,
                  reply_file, reply_text_file, microphones);
}

auto fields(PreemptPolicy& p) {
  auto& [enabled, priority, max_suspensions, min_gain] = p;
  return std::tie(enabled, priority, max_suspensions, min_gain);
}

auto fields(DaemonConfig& c) {
  auto& [files, backend, simulator, neato, valetudo, neato_serial, factory_map_path, factory_map,
         zones, strategy, poll_interval, bid_timeout, preempt, seed, default_deadline, schedule,
         sensors, speech, api, mqtt, state_dir, store_retention, logs_dir, log,
         send_robots_home_on_stop] = c;
  return std::tie(files, backend, simulator, neato, valetudo, neato_serial, factory_map_path,
                  factory_map, zones, strategy, poll_interval, bid_timeout, preempt, seed,
                  default_deadline, schedule, sensors, speech, api, mqtt, state_dir,
                  store_retention, logs_dir, log, send_robots_home_on_stop);
}

template <class T>
concept HasFields = requires(T& t) {
  fields(t);
};

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

// Changes one value so that it no longer compares equal.
template <class T>
void change(T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    v = !v;
  } else if constexpr (std::is_enum_v<T>) {
    v = T(std::underlying_type_t<T>(v) ^ 1);
  } else if constexpr (std::is_arithmetic_v<T>) {
    v = T(v + 1);
  } else if constexpr (std::is_same_v<T, std::string>) {
    v += "x";
  } else if constexpr (std::is_same_v<T, Duration>) {
    v += Duration(1);
  } else if constexpr (IsOptional<T>::value) {
    if (v) {
      v.reset();
    } else {
      v.emplace();
    }
  } else if constexpr (std::is_same_v<T, std::set<std::string>>) {
    v.insert("x");
  } else if constexpr (std::is_same_v<T, std::map<std::string, std::string>>) {
    v["x"] = "y";
  } else if constexpr (std::is_same_v<T, std::shared_ptr<const FactoryMap>>) {
    v = map_with(CellKind::Obstacle);  // same path, other content
  } else if constexpr (std::is_same_v<T, Secret>) {
    v = Secret(v.reveal() + "x");
  } else {
    static_assert(sizeof(T) == 0, "a field type the walk cannot change yet: add it to change()");
  }
}

// Changes the k-th leaf of `v` (k counts down); false when `v` has fewer leaves. A vector's
// leaves: one more element, then those of its first element if it has fields.
template <class T>
bool change_leaf(T& v, int& k) {
  if constexpr (HasFields<T>) {
    return std::apply([&](auto&... f) { return (change_leaf(f, k) || ...); }, fields(v));
  } else if constexpr (IsVector<T>::value) {
    if (k-- == 0) {
      v.emplace_back();
      return true;
    }
    if constexpr (HasFields<typename T::value_type>) {
      return !v.empty() && change_leaf(v.front(), k);
    }
    return false;
  } else {
    if (k-- != 0) return false;
    change(v);
    return true;
  }
}

TEST(ReloadTable, EveryFieldOfTheConfigIsSeenByTheTable) {
  const DaemonConfig bases[] = {sim_config(), neato_config(), valetudo_config(),
                                neato_serial_config()};
  std::set<std::string> keys_seen;
  int leaves = 0;
  for (int k = 0;; ++k) {
    std::set<std::string> reported;
    bool any = false;
    for (const DaemonConfig& base : bases) {
      DaemonConfig fresh = base;
      int left = k;
      if (!change_leaf(fresh, left)) continue;
      any = true;
      ReloadPlan plan = plan_reload(base, fresh);
      auto all = plan.applied;
      all.insert(all.end(), plan.restart_needed.begin(), plan.restart_needed.end());
      EXPECT_LE(all.size(), 1u) << "field " << k << " is in more than one row";
      reported.insert(all.begin(), all.end());
      // Keeping the running value of what needs a restart undoes exactly that part.
      DaemonConfig kept = fresh;
      keep_restart_settings(kept, base);
      ReloadPlan again = plan_reload(base, kept);
      EXPECT_THAT(again.restart_needed, IsEmpty()) << "field " << k;
      EXPECT_EQ(again.applied, plan.applied) << "field " << k;
    }
    if (!any) break;
    ++leaves;
    // Some fields only count for one backend (factory_map_path is the simulator's map there).
    EXPECT_FALSE(reported.empty())
        << "field " << k << " of DaemonConfig (depth first, as fields() list them) changed and "
        << "plan_reload() saw nothing: give it a row in reload_table()";
    keys_seen.insert(reported.begin(), reported.end());
  }
  EXPECT_EQ(leaves, 121);  // moves when a field is added; the bindings above make sure of that
  std::set<std::string> table_keys;
  for (const auto& s : reload_table()) {
    EXPECT_TRUE(table_keys.insert(std::string(s.key)).second) << s.key << " twice";
  }
  EXPECT_EQ(keys_seen, table_keys) << "a row no field reaches";
}

// --- The diff -----------------------------------------------------------------------------

TEST(ReloadPlan, NoChangeIsAnEmptyPlan) {
  for (const DaemonConfig& c : {sim_config(), neato_config()}) {
    DaemonConfig fresh = c;
    fresh.factory_map = map_with(CellKind::Empty);  // the map file read again, unchanged
    ReloadPlan plan = plan_reload(c, fresh);
    EXPECT_TRUE(plan.empty()) << ::testing::PrintToString(plan.applied)
                              << ::testing::PrintToString(plan.restart_needed);
    EXPECT_EQ(plan.steps, 0u);
  }
}

TEST(ReloadPlan, TheShippedExampleReadTwiceIsAnEmptyPlan) {
  roboclean::testing::TempDir dir;
  LoadOptions o;
  o.path = std::string(ROBOCLEAN_SOURCE_DIR) + "/config/roboclean.sim.toml";
  o.env.state_directory = dir / "state";
  auto a = load_config(o);
  auto b = load_config(o);
  ASSERT_TRUE(a && b);
  ASSERT_FALSE(a->sensors.empty());
  EXPECT_TRUE(plan_reload(*a, *b).empty());
}

struct Case {
  const char* key;
  Apply step;
  std::function<void(DaemonConfig&)> change;
  bool neato = false;
};

TEST(ReloadPlan, EachLiveSettingIsAppliedWithItsStep) {
  const std::vector<Case> cases = {
      {"zones", Apply::Zones, [](auto& c) { c.zones[0].aliases.push_back("by the mixer"); }},
      {"zones", Apply::Zones,
       [](auto& c) {
         c.zones.push_back(Zone{2, "Dock", {}, {2, 2, 4, 4}});
       }},
      {"zones", Apply::Zones, [](auto& c) { c.zones.clear(); }},
      {"schedule", Apply::Planner, [](auto& c) { c.schedule[0].minutes.push_back(14 * 60); }},
      {"backend.simulator.adhoc", Apply::Planner,
       [](auto& c) { c.simulator.adhoc.enabled = true; }},
      {"fleet.default_deadline", Apply::DefaultDeadline,
       [](auto& c) { c.default_deadline = Duration(60'000); }},
      {"log.level", Apply::LogLevels, [](auto& c) { c.log.level = "debug"; }},
      {"log.components", Apply::LogLevels, [](auto& c) { c.log.components["api"] = "trace"; }},
      {"stop.send_robots_home", Apply::Config, [](auto& c) { c.send_robots_home_on_stop = true; }},
      {"store.retention", Apply::Config, [](auto& c) { c.store_retention = Duration(86'400'000); }},
      {"conf.d", Apply::Config, [](auto& c) { c.files.push_back("/etc/roboclean/conf.d/a.toml"); }},
  };
  for (const auto& tc : cases) {
    SCOPED_TRACE(tc.key);
    DaemonConfig running = sim_config();
    DaemonConfig fresh = running;
    tc.change(fresh);
    ReloadPlan plan = plan_reload(running, fresh);
    EXPECT_THAT(plan.applied, ElementsAre(tc.key));
    EXPECT_THAT(plan.restart_needed, IsEmpty());
    EXPECT_TRUE(plan.needs(tc.step));
    EXPECT_EQ(plan.steps, 1u << unsigned(tc.step));  // and no other step
    EXPECT_FALSE(is_restart(tc.key));
  }
}

TEST(ReloadPlan, EachRestartSettingIsReportedAndNothingApplied) {
  const std::vector<Case> cases = {
      // The Neato account: URLs, credentials (also a secret whose file changed), robots.
      {"backend.neato", Apply::Restart, [](auto& c) { c.neato.beehive_url += "v2/"; }, true},
      {"backend.neato", Apply::Restart, [](auto& c) { c.neato.nucleo_url = "https://n/"; }, true},
      {"backend.neato", Apply::Restart, [](auto& c) { c.neato.email = "b@example.com"; }, true},
      {"backend.neato", Apply::Restart, [](auto& c) { c.neato.password = Secret("new"); }, true},
      {"backend.neato", Apply::Restart, [](auto& c) { c.neato.password_ref.credential = "p2"; },
       true},
      {"backend.neato", Apply::Restart, [](auto& c) { c.neato.robots.push_back("OPS2"); }, true},
      {"backend.neato", Apply::Restart,
       [](auto& c) {
         c.neato.zones.push_back({1, "OPS01234-ABCDEF", "map", "b1"});
       },
       true},
      {"factory.map", Apply::Restart, [](auto& c) { c.factory_map = map_with(CellKind::Obstacle); },
       true},
      {"factory.map", Apply::Restart, [](auto& c) { c.factory_map_path = "/other.map"; }, true},
      {"backend.kind", Apply::Restart, [](auto& c) { c.backend = BackendKind::Simulator; }, true},
      // The simulator: map (path and content), rates, pacing, spills.
      {"backend.simulator.map", Apply::Restart,
       [](auto& c) { c.factory_map = map_with(CellKind::Obstacle); }},
      {"backend.simulator.map", Apply::Restart, [](auto& c) { c.simulator.map_path = "/m2"; }},
      {"backend.simulator.low_battery", Apply::Restart,
       [](auto& c) { c.simulator.rates.low_battery = 25; }},
      {"backend.simulator.seed", Apply::Restart, [](auto& c) { c.simulator.rates.seed = 7; }},
      {"backend.simulator.step_period", Apply::Restart,
       [](auto& c) { c.simulator.step_period = Duration(20); }},
      {"backend.simulator.spills", Apply::Restart,
       [](auto& c) {
         c.simulator.spills.push_back({"peanut_flour", {0, 0, 1, 1}, 5.0});
       }},
      {"fleet.strategy", Apply::Restart, [](auto& c) { c.strategy = "nearest"; }},
      {"fleet.poll_interval", Apply::Restart, [](auto& c) { c.poll_interval = Duration(500); }},
      {"fleet.bid_timeout", Apply::Restart, [](auto& c) { c.bid_timeout = Duration(500); }},
      {"fleet.seed", Apply::Restart, [](auto& c) { c.seed = 9; }},
      // Sensors: any of their settings, not only how many there are.
      {"sensors", Apply::Restart, [](auto& c) { c.sensors[0].model_path = "/m2.json"; }},
      {"sensors", Apply::Restart, [](auto& c) { c.sensors[0].address = "AA:BB:CC:DD:EE:FF"; }},
      {"sensors", Apply::Restart, [](auto& c) { c.sensors[0].allergens = {"milk_powder"}; }},
      {"sensors", Apply::Restart, [](auto& c) { c.sensors.push_back(sensor()); }},
      {"api.listen", Apply::Restart,
       [](auto& c) { c.api.listen = {Endpoint::tcp("0.0.0.0", 8377)}; }},
      {"api.socket", Apply::Restart, [](auto& c) { c.api.socket = "/run/roboclean/api.sock"; }},
      {"api.token_file", Apply::Restart, [](auto& c) { c.api.token_file = "/etc/token"; }},
      {"api.static_dir", Apply::Restart, [](auto& c) { c.api.static_dir = "/usr/share/www"; }},
      {"api.allow_remote", Apply::Restart, [](auto& c) { c.api.allow_remote = true; }},
      {"api.allowed_hosts", Apply::Restart, [](auto& c) { c.api.allowed_hosts = {"robots.lan"}; }},
      {"api.max_event_streams", Apply::Restart, [](auto& c) { c.api.max_event_streams = 4; }},
      {"paths.state_dir", Apply::Restart, [](auto& c) { c.state_dir = "/srv/roboclean"; }},
      {"paths.logs_dir", Apply::Restart, [](auto& c) { c.logs_dir = "/srv/logs"; }},
  };
  for (const auto& tc : cases) {
    SCOPED_TRACE(tc.key);
    DaemonConfig running = tc.neato ? neato_config() : sim_config();
    DaemonConfig fresh = running;
    tc.change(fresh);
    ReloadPlan plan = plan_reload(running, fresh);
    EXPECT_THAT(plan.restart_needed, ElementsAre(tc.key));
    EXPECT_THAT(plan.applied, IsEmpty());
    EXPECT_EQ(plan.steps, 0u);
    EXPECT_TRUE(is_restart(tc.key));
  }
}

TEST(ReloadPlan, AMixedChangeAppliesSomeAndReportsTheRestInTableOrder) {
  DaemonConfig running = neato_config();
  DaemonConfig fresh = running;
  fresh.api.static_dir = "/usr/share/roboclean/www";
  fresh.neato.token = Secret("rotated");
  fresh.log.level = "debug";
  fresh.schedule.clear();
  ReloadPlan plan = plan_reload(running, fresh);
  EXPECT_THAT(plan.applied, ElementsAre("schedule", "log.level"));
  EXPECT_THAT(plan.restart_needed, ElementsAre("backend.neato", "api.static_dir"));
  EXPECT_TRUE(plan.needs(Apply::Planner));
  EXPECT_TRUE(plan.needs(Apply::LogLevels));
  EXPECT_FALSE(plan.needs(Apply::Zones));
}

TEST(ReloadPlan, KeepingRestartSettingsLeavesTheLiveOnesFresh) {
  DaemonConfig running = sim_config();
  DaemonConfig fresh = running;
  fresh.api.static_dir = "/usr/share/roboclean/www";
  fresh.simulator.rates.low_battery = 30;
  fresh.factory_map = map_with(CellKind::Obstacle);
  fresh.sensors[0].consecutive = 5;
  fresh.log.level = "warn";
  fresh.zones[0].name = "Mixing hall";
  keep_restart_settings(fresh, running);
  EXPECT_EQ(fresh.api.static_dir, "");
  EXPECT_EQ(fresh.simulator.rates.low_battery, running.simulator.rates.low_battery);
  EXPECT_EQ(fresh.factory_map, running.factory_map);  // the very map the simulator runs on
  EXPECT_EQ(fresh.sensors[0].consecutive, 3);
  EXPECT_EQ(fresh.log.level, "warn");
  EXPECT_EQ(fresh.zones[0].name, "Mixing hall");
  // The next reload of the same files reports the same pending restart again.
  DaemonConfig again = running;
  again.api.static_dir = "/usr/share/roboclean/www";
  EXPECT_THAT(plan_reload(fresh, again).restart_needed, ElementsAre("api.static_dir"));
}

}  // namespace
