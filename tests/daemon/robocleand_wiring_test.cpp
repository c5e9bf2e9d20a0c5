// Black-box tests of the parts robocleand wires from its config: emulated NIRONE sensors riding
// on simulated robots, the Neato cloud backend talking HTTPS to `roboclean sim serve`, and the
// Valetudo backend talking to `roboclean sim valetudo`.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/process.hpp"
#include "tests/support/sim_serve.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace roboclean::testing;
using namespace std::chrono_literals;

class Wired : public ::testing::Test {
 protected:
  std::string token() const {
    std::ifstream in(dir_ / "state/api-token");
    std::string t;
    in >> t;
    return t;
  }
  json get(const std::string& path) {
    auto r = unix_client(dir_ / "api.sock")->Get(path);
    if (!r || r->status != 200) return {};
    return json::parse(r->body);
  }
  json post_task(const json& body) {
    auto r = unix_client(dir_ / "api.sock")
                 ->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token()}}, body.dump(),
                        "application/json");
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, 201) << r->body;
    return json::parse(r->body);
  }
  // Waits until @p task (as posted) is done; @p now is its last view.
  bool task_done(const json& task, std::chrono::seconds within, json& now) {
    const std::string path = "/api/v1/tasks/" + std::to_string(task["id"].get<int>());
    return eventually(
        [&] {
          now = get(path);
          return now.is_object() && now["state"] == "done";
        },
        within);
  }
  // Waits until the fleet knows `count` robots, all online (so every one of them bids).
  bool robots_online(size_t count) {
    return eventually(
        [&] {
          json robots = get("/api/v1/robots");
          return robots.is_array() && robots.size() == count &&
                 std::all_of(robots.begin(), robots.end(),
                             [](const json& r) { return r["online"] == true; });
        },
        15s);
  }
  std::string common(const std::string& fleet_poll) const {
    return "[fleet]\npoll_interval = \"" + fleet_poll +
           "\"\n"
           "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
           (dir_ / "api.sock") + "\"\n[paths]\nstate_dir = \"" + (dir_ / "state") +
           "\"\nlogs_dir = \"" + (dir_ / "logs") + "\"\n";
  }

  TempDir dir_;
};

TEST_F(Wired, AnEmulatedSensorOnASimulatedRobotTurnsASpillIntoAnAlertAndAnAllergenTask) {
  // Peanut flour on a 4x4 zone next to robot 1's base (3, 7); robot 1 carries an emulated
  // NIRONE with the shipped model. Cleaning the zone must raise one alert and one allergen task.
  std::string config =
      "config_version = 1\n"
      "[backend.simulator]\nmap = \"" +
      source_path("config/factory.map") +
      "\"\nstep_period = \"10ms\"\n"
      "[[backend.simulator.spills]]\nmaterial = \"peanut_flour\"\n"
      "rect = [4, 4, 8, 8]\n"
      "[factory]\nzones_file = \"" +
      source_path("config/factory.zones.toml") +
      "\"\n[[zones]]\nid = 60\nname = \"Mixer apron\"\nrect = [4, 4, 8, 8]\n"
      "[[sensors]]\nid = \"nir-r1\"\ntransport = \"emulated\"\nrobot = 1\n"
      "model = \"" +
      source_path("config/nir/allergen-model.json") + "\"\nemulator_library = \"" +
      source_path("config/nir") +
      "\"\nscan_interval = \"15ms\"\npriority = 0\ndeadline = \"10m\"\n"
      // A second sensor whose lamp is still warming up: it shows so and scans nothing.
      "[[sensors]]\nid = \"nir-r2\"\ntransport = \"emulated\"\nrobot = 2\nwarm_up = \"1h\"\n"
      "model = \"" +
      source_path("config/nir/allergen-model.json") + "\"\nemulator_library = \"" +
      source_path("config/nir") + "\"\nscan_interval = \"15ms\"\n" + common("100ms");
  DaemonProcess daemon(dir_.write("roboclean.toml", config), dir_.path());
  ASSERT_THAT(daemon.start_ready(), HasSubstr("READY=1")) << daemon.output();
  ASSERT_TRUE(robots_online(3)) << daemon.output();
  json cleaning = post_task({{"zone", 60}, {"priority", 1}});
  ASSERT_TRUE(cleaning.contains("id"));

  json alerts;
  ASSERT_TRUE(eventually(
      [&] {
        alerts = get("/api/v1/alerts");
        return alerts.is_array() && !alerts.empty();
      },
      30s))
      << daemon.output();
  const json& alert = alerts.front();
  EXPECT_EQ(alert["allergen"], "peanut_flour");
  EXPECT_EQ(alert["sensor"], "nir-r1");
  EXPECT_EQ(alert["robot"], 1);
  EXPECT_EQ(alert["zone"], 60);
  ASSERT_TRUE(alert["task"].is_number()) << alert.dump();
  json task = get("/api/v1/tasks/" + std::to_string(alert["task"].get<int>()));
  EXPECT_EQ(task["origin"], "allergen");
  EXPECT_EQ(task["priority"], 0);
  EXPECT_EQ(task["zone"], 60);

  // The hit is also a JSON line in the logs directory, and every later hit in the same zone
  // while that task is pending makes no second task.
  std::string lines = whole_file(dir_ / "logs/allergens.jsonl");
  EXPECT_THAT(lines, HasSubstr("\"peanut_flour\"")) << lines;
  json allergen_tasks = get("/api/v1/tasks?origin=allergen");
  ASSERT_TRUE(allergen_tasks.is_array()) << allergen_tasks.dump();
  int unfinished = 0;
  for (const auto& t : allergen_tasks)
    unfinished += t["state"] != "done" && t["state"] != "failed" && t["state"] != "cancelled";
  EXPECT_LE(unfinished, 1) << allergen_tasks.dump();
  json sensors = get("/api/v1/sensors");
  ASSERT_EQ(sensors.size(), 2u) << sensors.dump();
  EXPECT_EQ(sensors[0]["warm_up_ms"], 0);
  EXPECT_EQ(sensors[0]["warming_up"], false);
  EXPECT_EQ(sensors[1]["id"], "nir-r2");
  EXPECT_EQ(sensors[1]["warm_up_ms"], 3'600'000);
  EXPECT_EQ(sensors[1]["warming_up"], true) << sensors.dump();
  EXPECT_GT(sensors[1]["warm_up_remaining_ms"].get<int64_t>(), 3'000'000);
  EXPECT_EQ(sensors[1]["scans"], 0);
  auto metrics = unix_client(dir_ / "api.sock")->Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_THAT(metrics->body, ::testing::Not(HasSubstr("roboclean_allergen_hits_total 0")));
  // Where the powder was seen is kept out of every route until its task is done.
  EXPECT_TRUE(eventually(
      [&] { return daemon.output().find("quarantined until it is done") != std::string::npos; },
      10s))
      << daemon.output();

  // Time to contain: the allergen task's start and end reach its alert and /metrics.
  json cleaned;
  ASSERT_TRUE(eventually(
      [&] {
        for (const json& a : get("/api/v1/alerts")) {
          if (a["time_to_clean_s"].is_number()) cleaned = a;
        }
        return cleaned.is_object();
      },
      60s))
      << get("/api/v1/alerts").dump();
  EXPECT_GE(cleaned["time_to_contain_s"].get<double>(), 0.0) << cleaned.dump();
  EXPECT_LE(cleaned["time_to_contain_s"].get<double>(), cleaned["time_to_clean_s"].get<double>());
  metrics = unix_client(dir_ / "api.sock")->Get("/metrics");
  ASSERT_TRUE(metrics);
  for (const char* h : {"roboclean_allergen_time_to_contain_seconds_count 0",
                        "roboclean_allergen_time_to_clean_seconds_count 0"}) {
    EXPECT_THAT(metrics->body, HasSubstr(std::string(h).substr(0, std::string(h).size() - 2)));
    EXPECT_THAT(metrics->body, ::testing::Not(HasSubstr(h)));
  }
  daemon.kill(SIGTERM);
  EXPECT_EQ(daemon.wait(), 0) << daemon.output();
}

TEST_F(Wired, ABadSensorConfigIsRefusedWithThePlace) {
  std::string config = "config_version = 1\n[backend.simulator]\nmap = \"" +
                       source_path("config/factory.map") +
                       "\"\n[[sensors]]\nid = \"nir-x\"\ntransport = \"ble\"\nzone = 1\n"
                       "model = \"/nonexistent/model.json\"\nemulator_seed = 3\n"
                       "[[sensors]]\nid = \"nir-y\"\ntransport = \"wifi\"\nrobot = 1\n"
                       "address = \"/dev/ttyUSB0\"\nmodel = \"" +
                       source_path("config/nir/allergen-model.json") + "\"\n" + common("1s");
  std::string path = dir_.write("roboclean.toml", config);
  auto r = run_command(robocleand_binary() + " --config " + path + " --check-config");
  EXPECT_EQ(r.exit_code, 78) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sensors[0].address"));
  EXPECT_THAT(r.output, HasSubstr("sensors[0].model"));
  EXPECT_THAT(r.output, HasSubstr("sensors[0].emulator_seed"));
  EXPECT_THAT(r.output, HasSubstr("sensors[0].zone"));  // no zone 1 without a zones file
  EXPECT_THAT(r.output, HasSubstr("sensors[1].transport: \"wifi\" is not ble, rfcomm, serial"));
  EXPECT_THAT(r.output, HasSubstr(path + ":"));
}

TEST_F(Wired, TheNeatoBackendCleansAZoneThroughTheCloudApi) {
  SimServe cloud(dir_);
  json creds = cloud.wait_ready();
  ASSERT_TRUE(creds.contains("beehive_url")) << cloud.output();
  std::vector<std::string> serials;
  std::string config = cloud.neato_config(creds, serials) + common("200ms");
  DaemonProcess daemon(dir_.write("roboclean.toml", config), dir_.path());
  ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();

  ASSERT_TRUE(robots_online(serials.size())) << daemon.output();
  json t = post_task({{"zone", 60}, {"priority", 0}});
  json now;
  ASSERT_TRUE(task_done(t, 30s, now)) << now.dump() << "\n"
                                      << daemon.output() << "\n"
                                      << cloud.output();
  // Robot 1's base (3, 7) is next to the zone; all bid 0 (no tasks yet), the tie goes to 1.
  EXPECT_EQ(now["robot"], 1) << get("/api/v1/auctions").dump();
  // The password never reaches the log.
  EXPECT_THAT(daemon.output(), ::testing::Not(HasSubstr(creds["password"].get<std::string>())));
  daemon.kill(SIGTERM);
  EXPECT_EQ(daemon.wait(), 0) << daemon.output();
}

TEST_F(Wired, TheValetudoBackendCleansAZoneAndShowsWhereTheRobotsAre) {
  SimValetudo robots(dir_);
  const std::string backend = robots.config(3);
  ASSERT_FALSE(backend.empty()) << robots.output();
  DaemonProcess daemon(dir_.write("roboclean.toml", backend + common("100ms")), dir_.path());
  ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
  ASSERT_TRUE(robots_online(3)) << daemon.output();
  json t = post_task({{"zone", 60}, {"priority", 0}});
  std::string path = "/api/v1/tasks/" + std::to_string(t["id"].get<int>());
  json now;
  bool seen_away = false;
  ASSERT_TRUE(eventually(
      [&] {
        // The live floor places robot 1 from its map: off its base (3, 7) while it works.
        const json floor = get("/api/v1/floor");
        for (const json& r : floor.value("robots", json::array())) {
          if (r["id"] == 1 && (r["x"] != 3 || r["y"] != 7)) seen_away = true;
        }
        now = get(path);
        return now.is_object() && now["state"] == "done";
      },
      30s))
      << now.dump() << "\n"
      << daemon.output() << "\n"
      << robots.output();
  EXPECT_EQ(now["robot"], 1) << get("/api/v1/auctions").dump();
  EXPECT_TRUE(seen_away) << "the floor never showed robot 1 away from its base";
  json floor = get("/api/v1/floor");
  ASSERT_EQ(floor["robots"].size(), 3u) << floor.dump();
  daemon.kill(SIGTERM);
  EXPECT_EQ(daemon.wait(), 0) << daemon.output();
}

// A robot that pushes its state (as real Valetudo robots do) is followed between polls: with a
// poll only every minute, the run is seen to start and to end from the pushes alone.
TEST_F(Wired, AValetudoRobotsPushedStateFinishesATaskWithoutWaitingForAPoll) {
  SimValetudo robots(dir_);
  const std::string backend = robots.config(3);
  ASSERT_FALSE(backend.empty()) << robots.output();
  DaemonProcess daemon(dir_.write("roboclean.toml", backend + common("60s")), dir_.path());
  ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
  ASSERT_TRUE(robots_online(3)) << daemon.output();
  const auto posted = std::chrono::steady_clock::now();
  json t = post_task({{"zone", 60}, {"priority", 0}});
  json now;
  ASSERT_TRUE(task_done(t, 45s, now)) << now.dump() << "\n"
                                      << daemon.output() << "\n"
                                      << robots.output();
  EXPECT_LT(std::chrono::steady_clock::now() - posted, 55s) << "a poll, not a push, ended it";
  daemon.kill(SIGTERM);
  EXPECT_EQ(daemon.wait(), 0) << daemon.output();
}

TEST_F(Wired, ValetudoCalibratePrintsTheRobotsFrameAndChecksTheFit) {
  SimValetudo robots(dir_);
  const std::string backend = robots.config(3);
  ASSERT_FALSE(backend.empty()) << robots.output();
  const std::string good = dir_.write("good.toml", backend);
  auto shown = run_command(roboclean_binary() + " valetudo calibrate 1 --config " + good);
  EXPECT_EQ(shown.exit_code, 0) << shown.output;
  EXPECT_THAT(shown.output, HasSubstr("Valetudo RoboCleanSimRobot, map id 1"));
  EXPECT_THAT(shown.output, HasSubstr("charger  at ("));
  auto checked =
      run_command(roboclean_binary() + " valetudo calibrate 1 --config " + good + " --check");
  EXPECT_EQ(checked.exit_code, 0) << checked.output;
  EXPECT_THAT(checked.output, HasSubstr("one grid cell is 50.0 cm"));
  EXPECT_THAT(checked.output, HasSubstr("by this fit the robot stands on grid cell (3, 7)"));
  // A fourth pair written down five cells wrong is found.
  std::string text = backend;
  const size_t at = text.find("]]\n", text.find("calibration = "));  // robot 1's, at its end
  text.insert(at + 1, ", [30, 20, 2655, 2145]");
  auto wrong = run_command(roboclean_binary() + " valetudo calibrate 1 --config " +
                           dir_.write("wrong.toml", text) + " --check");
  EXPECT_EQ(wrong.exit_code, 1) << wrong.output;
  EXPECT_THAT(wrong.output, HasSubstr("more than one cell off"));
  EXPECT_THAT(wrong.output, HasSubstr("the pair furthest off is [30, 20, ...]"));
}

// Issue 21 on the Neato backend: every robot busy with a routine zone, then urgent work. One
// routine run is stopped through the cloud API (suspended), the urgent zone is cleaned, and the
// routine zone is started again (a Neato robot cannot resume another run); all end done.
TEST_F(Wired, UrgentWorkSuspendsARoutineRunThroughTheNeatoApi) {
  SimServe cloud(dir_);
  json creds = cloud.wait_ready();
  ASSERT_TRUE(creds.contains("beehive_url")) << cloud.output();
  std::vector<std::string> serials;
  std::string config = cloud.neato_config(creds, serials) + common("100ms");
  DaemonProcess daemon(dir_.write("roboclean.toml", config), dir_.path());
  ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
  ASSERT_TRUE(robots_online(serials.size())) << daemon.output();
  ASSERT_EQ(serials.size(), 3u);
  std::vector<std::string> routine;
  for (int zone : {8, 5, 6}) {
    json t = post_task({{"zone", zone}, {"priority", 2}});
    ASSERT_TRUE(t.contains("id")) << t.dump();
    routine.push_back("/api/v1/tasks/" + std::to_string(t["id"].get<int>()));
  }
  auto all_in = [&](const std::vector<std::string>& paths, const char* state) {
    for (const auto& p : paths) {
      if (get(p)["state"] != state) return false;
    }
    return true;
  };
  ASSERT_TRUE(eventually([&] { return all_in(routine, "running"); }, 20s)) << daemon.output();
  json urgent = post_task({{"zone", 60}, {"priority", 0}});
  std::string urgent_path = "/api/v1/tasks/" + std::to_string(urgent["id"].get<int>());
  std::string suspended;
  ASSERT_TRUE(eventually(
      [&] {
        for (const auto& p : routine) {
          if (get(p)["state"] == "suspended") suspended = p;
        }
        return !suspended.empty();
      },
      10s))
      << get("/api/v1/tasks").dump() << "\n"
      << daemon.output();
  std::vector<std::string> every = routine;
  every.push_back(urgent_path);
  ASSERT_TRUE(eventually([&] { return all_in(every, "done"); }, 90s))
      << get("/api/v1/tasks").dump() << "\n"
      << daemon.output();
  json s = get(suspended);
  EXPECT_EQ(s["suspensions"], 1) << s.dump();
  EXPECT_EQ(s["swept"], 0) << "the Neato API does not say how much of a zone is done";
  EXPECT_LT(get(urgent_path)["finished"].get<std::string>(), s["finished"].get<std::string>());
  daemon.kill(SIGTERM);
  EXPECT_EQ(daemon.wait(), 0) << daemon.output();
}

}  // namespace
