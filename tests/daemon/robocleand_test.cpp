// Black-box tests of the real robocleand: check-config, READY, the API and its token, SIGHUP,
// SIGTERM, and kill -9 with no acknowledged task lost.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <nlohmann/json.hpp>
#include <thread>

#include "daemon/config/exit_codes.hpp"
#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace roboclean::testing;
using namespace std::chrono_literals;

std::string src(const std::string& rel) {
  return std::string(ROBOCLEAN_SOURCE_DIR) + "/" + rel;
}

std::string config_text(const TempDir& dir, const std::string& extra = "") {
  return "config_version = 1\n"
         "[backend.simulator]\nmap = \"" +
         src("config/factory.map") +
         "\"\nstep_period = \"20ms\"\n"
         "[factory]\nzones_file = \"" +
         src("config/factory.zones.toml") +
         "\"\n"
         "[fleet]\npoll_interval = \"200ms\"\n"
         "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
         (dir / "api.sock") +
         "\"\n"
         "[paths]\nstate_dir = \"" +
         (dir / "state") + "\"\n" + extra;
}

class Robocleand : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = dir_.write("roboclean.toml", config_text(dir_));
    daemon_ = std::make_unique<DaemonProcess>(config_, dir_.path());
  }
  std::string token() const {
    std::ifstream in(dir_ / "state/api-token");
    std::string t;
    in >> t;
    return t;
  }
  httplib::Headers auth() const { return {{"Authorization", "Bearer " + token()}}; }
  std::unique_ptr<httplib::Client> api() const { return unix_client(dir_ / "api.sock"); }
  json post_task(const json& body, int expect = 201) {
    auto r = api()->Post("/api/v1/tasks", auth(), body.dump(), "application/json");
    EXPECT_TRUE(r);
    if (!r) return {};
    EXPECT_EQ(r->status, expect) << r->body;
    return json::parse(r->body);
  }
  json get(const std::string& path) {
    auto r = api()->Get(path);
    EXPECT_TRUE(r) << path;
    if (!r) return {};
    EXPECT_EQ(r->status, 200) << path << ": " << r->body;
    return json::parse(r->body);
  }

  TempDir dir_;
  std::string config_;
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(Robocleand, CheckConfigListsEveryErrorAndExits78) {
  std::string bad = dir_.write("bad.toml", config_text(dir_,
                                                       "[stop]\nsend_robots_home = 1\n"
                                                       "[log]\nlevel = \"loud\"\n"));
  auto r = run_command(robocleand_binary() + " --config " + bad + " --check-config");
  EXPECT_EQ(r.exit_code, roboclean::config::kExitConfig) << r.output;
  EXPECT_THAT(r.output, HasSubstr(bad + ":15:20: stop.send_robots_home: must be true or false"));
  EXPECT_THAT(r.output, HasSubstr(bad + ":17:9: log.level: \"loud\" is not one of"));
  auto ok = run_command(robocleand_binary() + " --config " + config_ + " --check-config");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("configuration OK"));
  // Started (not just checked) with a bad config, it exits 78 as well, and sends no READY.
  DaemonProcess broken(bad, dir_.path());
  broken.start();
  EXPECT_EQ(broken.wait(), roboclean::config::kExitConfig);
  EXPECT_EQ(broken.notify().wait_for("READY=1", 50ms), "");
}

TEST_F(Robocleand, StartsToReadyWithinASecondAndServesTcpAndUnix) {
  auto t0 = std::chrono::steady_clock::now();
  std::string ready = daemon_->start_ready();
  auto took = std::chrono::steady_clock::now() - t0;
  ASSERT_THAT(ready, HasSubstr("READY=1")) << daemon_->output();
  EXPECT_LT(took, scaled(1s));                     // a budget: slow machines and TSan set the scale
  EXPECT_THAT(ready, HasSubstr("robots online"));  // robots are found just after READY
  auto api = ready.substr(ready.find("X_ROBOCLEAN_API=") + 16);
  std::string tcp = api.substr(0, api.find(' '));
  ASSERT_TRUE(tcp.starts_with("http://127.0.0.1:")) << ready;
  httplib::Client client(tcp);
  auto status = client.Get("/api/v1/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(json::parse(status->body)["robots"]["total"], 3);
  EXPECT_EQ(get("/api/v1/zones").size(), 8u);
  auto metrics = client.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_THAT(metrics->body, HasSubstr("roboclean_robots{state=\"idle\"} 3"));
  EXPECT_THAT(metrics->body, HasSubstr("roboclean_polls_total"));
  // The token file: made on first start, 0640, and never in the log.
  struct stat st {};
  ASSERT_EQ(::stat((dir_ / "state/api-token").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(daemon_->output().find(token()), std::string::npos);
}

TEST_F(Robocleand, PetsTheWatchdogFromItsMainLoopWhenSystemdAsks) {
  // WatchdogSec=400ms as systemd would pass it: WATCHDOG=1 every 200 ms (without it the
  // heartbeat is every 5 s, so three beats a second apart could not come).
  daemon_.reset();  // its notify socket has the same path
  daemon_ = std::make_unique<DaemonProcess>(
      config_, dir_.path(), std::map<std::string, std::string>{{"WATCHDOG_USEC", "400000"}});
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  for (int beat = 0; beat < 3; ++beat) {
    ASSERT_THAT(daemon_->notify().wait_for("WATCHDOG=1", 1s), HasSubstr("STATUS="))
        << "beat " << beat << "\n"
        << daemon_->output();
  }
}

TEST_F(Robocleand, ChangesNeedTheTokenAndBadRequestsSayWhatIsWrong) {
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  auto c = api();
  auto none = c->Post("/api/v1/tasks", R"({"zone": 2})", "application/json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_THAT(none->body, HasSubstr("Bearer"));
  httplib::Headers wrong = {{"Authorization", "Bearer " + std::string(64, '0')}};
  EXPECT_EQ(c->Delete("/api/v1/zones/2", wrong)->status, 401);
  EXPECT_EQ(
      c->Post("/api/v1/speech", wrong, R"({"phrase":"by the oven"})", "application/json")->status,
      401);
  EXPECT_EQ(get("/api/v1/tasks").size(), 0u);

  auto bad_json = c->Post("/api/v1/tasks", auth(), "{zone: 2", "application/json");
  EXPECT_EQ(bad_json->status, 400);
  EXPECT_THAT(bad_json->body, HasSubstr("body: must be a JSON object"));
  EXPECT_THAT(post_task({{"zone", 2}, {"priority", "high"}}, 400).dump(), HasSubstr("priority"));
  EXPECT_THAT(post_task({{"zone", 2}, {"colour", "red"}}, 400).dump(),
              HasSubstr("colour: unknown"));
  EXPECT_THAT(post_task({{"zone", "the moon"}}, 404).dump(), HasSubstr("no zone"));
  EXPECT_THAT(post_task({{"zone", 2}, {"deadline", "soon"}}, 400).dump(), HasSubstr("deadline"));
  auto filter = c->Get("/api/v1/tasks?state=lost");
  EXPECT_EQ(filter->status, 400);
  EXPECT_THAT(filter->body, HasSubstr("state: \\\"lost\\\""));
  EXPECT_EQ(c->Get("/api/v1/nothing")->status, 404);
}

TEST_F(Robocleand, TasksByIdNameAliasAndSpeechAreStoredListedAndCancelled) {
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  json a = post_task({{"zone", 2}, {"within", "2h"}, {"priority", 1}});
  json b = post_task({{"zone", "Packing aisle"}, {"deadline", "2030-01-01T06:00:00Z"}});
  json c = post_task({{"zone", "by the oven"}});
  EXPECT_EQ(b["deadline"], "2030-01-01T06:00:00.000Z");
  EXPECT_EQ(c["zone"], 1);
  auto said =
      api()->Post("/api/v1/speech", auth(),
                  R"({"phrase": "Clean next to the coffee roaster, please"})", "application/json");
  ASSERT_EQ(said->status, 201) << said->body;
  EXPECT_EQ(json::parse(said->body)["tasks"][0]["zone"], 2);
  EXPECT_EQ(json::parse(said->body)["tasks"][0]["origin"], "speech");
  EXPECT_EQ(json::parse(said->body)["action"], "tasks_added");
  auto song =
      api()->Post("/api/v1/speech", auth(), R"({"phrase": "sing a song"})", "application/json");
  EXPECT_EQ(song->status, 200);
  EXPECT_EQ(json::parse(song->body)["action"], "none");
  EXPECT_EQ(json::parse(song->body)["understood"], false);
  auto negated =
      api()->Post("/api/v1/speech", auth(),
                  R"({"phrase": "don't clean next to the coffee roaster"})", "application/json");
  EXPECT_EQ(json::parse(negated->body)["action"], "none");

  EXPECT_EQ(get("/api/v1/tasks").size(), 4u);
  EXPECT_EQ(get("/api/v1/tasks?zone=2").size(), 2u);
  EXPECT_EQ(get("/api/v1/tasks?origin=speech").size(), 1u);
  auto cancel = api()->Delete("/api/v1/tasks/" + std::to_string(a["id"].get<int>()), auth());
  ASSERT_EQ(cancel->status, 200) << cancel->body;
  EXPECT_EQ(json::parse(cancel->body)["state"], "cancelled");
  EXPECT_EQ(api()->Delete("/api/v1/tasks/999", auth())->status, 404);
  EXPECT_EQ(get("/api/v1/tasks?state=cancelled").size(), 1u);
  json one = get("/api/v1/tasks/" + std::to_string(a["id"].get<int>()));
  ASSERT_GE(one["history"].size(), 2u);
  EXPECT_EQ(one["history"].front()["state"], "queued");
  EXPECT_EQ(one["history"].back()["state"], "cancelled");

  // Zones at run time: added, refused when outside the map, deleted, and kept across a restart.
  auto z = api()->Post(
      "/api/v1/zones", auth(),
      R"({"id": 40, "name": "Dock", "aliases": ["by the dock"], "rect": [50, 30, 60, 40]})",
      "application/json");
  ASSERT_EQ(z->status, 201) << z->body;
  auto outside = api()->Post("/api/v1/zones", auth(), R"({"id": 41, "rect": [0, 0, 100, 2]})",
                             "application/json");
  EXPECT_EQ(outside->status, 400);
  EXPECT_THAT(outside->body, HasSubstr("outside"));
  EXPECT_EQ(api()->Delete("/api/v1/zones/2", auth())->status, 409);  // the speech task needs it
  EXPECT_EQ(api()->Delete("/api/v1/zones/8", auth())->status, 200);
  daemon_->kill(SIGTERM);
  EXPECT_EQ(daemon_->wait(), 0);
  DaemonProcess again(config_, dir_.path());
  ASSERT_THAT(again.start_ready(), HasSubstr("READY=1")) << again.output();
  json zones = get("/api/v1/zones");
  EXPECT_EQ(zones.size(), 8u);  // 8 configured - zone 8 + zone 40
  EXPECT_TRUE(std::any_of(zones.begin(), zones.end(), [](const json& j) { return j["id"] == 40; }));
  EXPECT_EQ(get("/api/v1/tasks?state=unfinished").size(), 3u);
}

TEST_F(Robocleand, ATaskIsAuctionedAllocatedAndCompletedOnTheSimulator) {
  // Fast real time: 5 ms steps, and a 2x2 zone next to robot 1's base (3, 7).
  std::string text = config_text(dir_,
                                 "[[zones]]\nid = 60\nname = \"Base corner\"\n"
                                 "rect = [4, 6, 6, 8]\n");
  text.replace(text.find("\"20ms\""), 6, "\"5ms\"");
  text.replace(text.find("\"200ms\""), 7, "\"100ms\"");
  dir_.write("roboclean.toml", text);
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  json t = post_task({{"zone", 60}, {"priority", 0}});
  std::string path = "/api/v1/tasks/" + std::to_string(t["id"].get<int>());
  json now;
  ASSERT_TRUE(eventually(
      [&] {
        now = get(path);
        return now["state"] == "done";
      },
      5s))
      << "task done: " << now.dump() << "\n"
      << daemon_->output();
  EXPECT_EQ(now["robot"], 1);
  EXPECT_FALSE(now["started"].is_null());
  std::vector<std::string> states;
  for (const auto& h : now["history"])
    states.push_back(h["state"]);
  EXPECT_THAT(states, ::testing::IsSupersetOf({"queued", "allocated", "running", "done"}));
  json auctions = get("/api/v1/auctions");
  ASSERT_GE(auctions.size(), 1u);
  EXPECT_EQ(auctions.back()["task"], t["id"]);
  EXPECT_EQ(auctions.back()["winner"], 1);
  EXPECT_EQ(auctions.back()["bids"].size(), 3u);
  // The metrics count what the auction log shows (recontract, the default, auctions a task
  // again while it waits, so there may be more than one).
  size_t proposals = 0;
  for (const auto& a : auctions)
    for (const auto& b : a["bids"])
      proposals += b["bid"].is_null() ? 0 : 1;
  auto metrics = api()->Get("/metrics");
  EXPECT_THAT(metrics->body,
              HasSubstr("roboclean_auctions_total " + std::to_string(auctions.size())));
  EXPECT_THAT(metrics->body, HasSubstr("roboclean_tasks{state=\"done\"} 1"));
  EXPECT_THAT(metrics->body,
              HasSubstr("roboclean_bids_total{kind=\"propose\"} " + std::to_string(proposals)));
}

TEST_F(Robocleand, SighupAppliesAGoodConfigAndKeepsTheOldOneOnABadOne) {
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  json t = post_task({{"zone", 2}});
  dir_.write("roboclean.toml", config_text(dir_,
                                           "[[zones]]\nid = 50\nname = \"Dock\"\n"
                                           "rect = [50, 30, 60, 40]\n"));
  daemon_->kill(SIGHUP);
  std::string reloading = daemon_->notify().wait_for("RELOADING=1", 3s);
  EXPECT_THAT(reloading, HasSubstr("MONOTONIC_USEC="));
  ASSERT_THAT(daemon_->notify().wait_for("READY=1", 3s), HasSubstr("READY=1"));
  EXPECT_EQ(get("/api/v1/zones").size(), 9u);

  dir_.write("roboclean.toml", config_text(dir_, "[stop]\nsend_robots_home = 7\n"));
  daemon_->kill(SIGHUP);
  ASSERT_THAT(daemon_->notify().wait_for("RELOADING=1", 3s), HasSubstr("RELOADING=1"));
  std::string ready = daemon_->notify().wait_for("READY=1", 3s);
  EXPECT_THAT(ready, HasSubstr("last reload rejected"));
  EXPECT_EQ(get("/api/v1/zones").size(), 9u);
  json status = get("/api/v1/status");
  EXPECT_THAT(status["last_reload_error"].get<std::string>(), HasSubstr("stop.send_robots_home"));
  EXPECT_EQ(get("/api/v1/tasks?state=unfinished").size(), 1u);
  EXPECT_THAT(daemon_->output(), HasSubstr("reload rejected"));
}

TEST_F(Robocleand, SighupNamesWhatWaitsForARestartAndAppliesTheRest) {
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  // A drop-in: a zone (applied live), the dashboard and a simulator rate (read only at start).
  std::string dropin = dir_.write("conf.d/50-more.toml",
                                  "[backend.simulator]\nlow_battery = 25.0\n"
                                  "[api]\nstatic_dir = \"" +
                                      src("dashboard") +
                                      "\"\n"
                                      "[[zones]]\nid = 50\nname = \"Dock\"\n"
                                      "rect = [50, 30, 60, 40]\n");
  const std::string line = "restart needed for: backend.simulator.low_battery, api.static_dir";
  daemon_->kill(SIGHUP);
  ASSERT_THAT(daemon_->notify().wait_for("RELOADING=1", 3s), HasSubstr("RELOADING=1"));
  EXPECT_THAT(daemon_->notify().wait_for("READY=1", 3s), HasSubstr(line));
  EXPECT_EQ(get("/api/v1/zones").size(), 9u);
  json status = get("/api/v1/status");
  EXPECT_EQ(status["restart_needed"], json({"backend.simulator.low_battery", "api.static_dir"}));
  EXPECT_EQ(status["last_reload_error"], "");
  std::string out = daemon_->output();
  size_t at = out.find(line);
  ASSERT_NE(at, std::string::npos) << out;
  EXPECT_EQ(out.find("restart needed for", at + 1), std::string::npos) << "one line only";
  EXPECT_THAT(out, HasSubstr("applied: conf.d, zones"));
  auto page = api()->Get("/index.html");  // still no dashboard: that waits for the restart
  ASSERT_TRUE(page);
  EXPECT_NE(page->status, 200);

  // Taken back: nothing waits any more, and the zone goes again.
  std::filesystem::remove(dropin);
  daemon_->kill(SIGHUP);
  ASSERT_THAT(daemon_->notify().wait_for("RELOADING=1", 3s), HasSubstr("RELOADING=1"));
  EXPECT_THAT(daemon_->notify().wait_for("READY=1", 3s), Not(HasSubstr("restart needed")));
  EXPECT_EQ(get("/api/v1/status")["restart_needed"], json::array());
  EXPECT_EQ(get("/api/v1/zones").size(), 8u);
}

TEST_F(Robocleand, SigtermStopsCleanly) {
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  daemon_->kill(SIGTERM);
  EXPECT_THAT(daemon_->notify().wait_for("STOPPING=1", 3s), HasSubstr("STOPPING=1"));
  EXPECT_EQ(daemon_->wait(), 0) << daemon_->output();
  EXPECT_FALSE(std::filesystem::exists(dir_ / "api.sock"));
}

TEST_F(Robocleand, NoAcknowledgedTaskIsLostToKillMinus9) {
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  // httplib parses its first response with a function-local static regex built inside the
  // uninstrumented library, whose guard TSan cannot see: that first parse happens here, before
  // the client threads, as a process's first request would in use.
  ASSERT_TRUE(api()->Get("/api/v1/status"));
  std::vector<int64_t> acknowledged;
  std::mutex mutex;
  std::atomic<bool> stop{false};
  std::vector<std::thread> clients;
  std::string bearer = "Bearer " + token();
  for (int i = 0; i < 3; ++i) {
    clients.emplace_back([&, i] {
      auto c = unix_client(dir_ / "api.sock");
      c->set_connection_timeout(0, 200'000);
      while (!stop) {
        auto r = c->Post("/api/v1/tasks", {{"Authorization", bearer}}, json{{"zone", 1 + i}}.dump(),
                         "application/json");
        if (r && r->status == 201) {
          std::lock_guard lock(mutex);
          acknowledged.push_back(json::parse(r->body)["id"].get<int64_t>());
        }
      }
    });
  }
  // Kill it in the middle of a stream of acknowledged writes.
  auto acknowledged_count = [&] {
    std::lock_guard lock(mutex);
    return acknowledged.size();
  };
  EXPECT_TRUE(eventually([&] { return acknowledged_count() > 20; }, 10s))
      << "20 tasks acknowledged";
  daemon_->kill(SIGKILL);
  stop = true;
  for (auto& t : clients)
    t.join();
  ASSERT_GT(acknowledged.size(), 3u);
  DaemonProcess again(config_, dir_.path());
  ASSERT_THAT(again.start_ready(), HasSubstr("READY=1")) << again.output();
  json open = get("/api/v1/tasks?state=unfinished&limit=100000");
  std::set<int64_t> ids;
  for (const auto& t : open)
    ids.insert(t["id"].get<int64_t>());
  for (int64_t id : acknowledged)
    EXPECT_TRUE(ids.contains(id)) << "task " << id << " lost";
  EXPECT_THAT(again.output(), HasSubstr(std::to_string(ids.size()) + " unfinished tasks restored"));
  // New tasks never reuse an acknowledged id.
  json next = post_task({{"zone", 2}});
  EXPECT_GT(next["id"].get<int64_t>(), *ids.rbegin());
}

TEST_F(Robocleand, OperatorCliSpeaksTheApi) {
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  std::string cli = roboclean_binary() + " ";
  std::string conn =
      " --socket " + (dir_ / "api.sock") + " --token-file " + (dir_ / "state/api-token");
  auto add =
      run_command(cli + "tasks add 'next to the coffee roaster' --within 90m --priority 1" + conn);
  EXPECT_EQ(add.exit_code, 0) << add.output;
  EXPECT_THAT(add.output, HasSubstr("task 1 queued for zone 2"));
  auto list = run_command(cli + "tasks list --zone 2" + conn);
  EXPECT_EQ(list.exit_code, 0) << list.output;
  EXPECT_THAT(list.output, HasSubstr("ID  ZONE  STATE"));
  auto as_json = run_command(cli + "tasks --json" + conn);
  ASSERT_EQ(as_json.exit_code, 0) << as_json.output;
  EXPECT_EQ(json::parse(as_json.output).size(), 1u);
  auto status = run_command(cli + "status" + conn);
  EXPECT_THAT(status.output, HasSubstr("robots: 3/3 online"));
  auto robots = run_command(cli + "robots" + conn);
  EXPECT_THAT(robots.output, HasSubstr("Sim Botvac 1"));
  auto zones = run_command(cli + "zones --json" + conn);
  EXPECT_EQ(json::parse(zones.output).size(), 8u);
  EXPECT_EQ(run_command(cli + "alerts" + conn).exit_code, 0);
  auto cancel = run_command(cli + "tasks cancel 1" + conn);
  EXPECT_THAT(cancel.output, HasSubstr("task 1 cancelled"));
  auto missing = run_command(cli + "tasks cancel 77" + conn);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("(HTTP 404)"));
  auto no_token = run_command(cli + "tasks add 2 --socket " + (dir_ / "api.sock") +
                              " --token-file /nonexistent/token");
  EXPECT_EQ(no_token.exit_code, 1);
  EXPECT_THAT(no_token.output, HasSubstr("/nonexistent/token"));
  auto down = run_command(cli + "status --api http://127.0.0.1:1");
  EXPECT_EQ(down.exit_code, 1);
  EXPECT_THAT(down.output, HasSubstr("cannot reach robocleand at http://127.0.0.1:1"));
}

TEST_F(Robocleand, EventStreamCarriesTaskChanges) {
  ASSERT_THAT(daemon_->start_ready(), HasSubstr("READY=1")) << daemon_->output();
  std::string received;  // the listener's until it is joined
  std::atomic<bool> subscribed{false}, got{false};
  std::thread listener([&] {
    auto c = api();
    c->Get("/api/v1/events", [&](const char* data, size_t n) {
      received.append(data, n);
      // The stream's opening comment comes after the daemon has registered the subscriber.
      if (received.find(": robocleand event stream") != std::string::npos) subscribed = true;
      if (received.find("event: task") != std::string::npos) {
        got = true;
        return false;
      }
      return true;
    });
  });
  bool ok = eventually([&] { return subscribed.load(); }, 5s);
  EXPECT_TRUE(ok) << "the event stream opened";
  if (ok) post_task({{"zone", 4}});
  EXPECT_TRUE(ok && eventually([&] { return got.load(); }, 5s)) << "a task event";
  daemon_->kill(SIGTERM);
  listener.join();
  EXPECT_TRUE(got) << received;
  EXPECT_THAT(received, HasSubstr("\"zone\":4"));
}

}  // namespace
