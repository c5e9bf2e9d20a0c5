// Crash recovery at scale: robocleand on the Neato backend against `roboclean sim serve` (whose
// robots go on when robocleand dies, as real ones do) is killed with SIGKILL again and again at
// seeded moments, under a steady stream of tasks added through the API. After every restart:
// every acknowledged task is there, in a consistent state; no robot holds two running tasks; and
// a task that was running when robocleand died is adopted by its robot if that robot is still
// cleaning it, or re-queued, never given to a second robot while the first goes on.
//
// ROBOCLEAN_KILL_ROUNDS sets the number of kills (50 by default); the figures are printed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/sim_serve.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

int kill_rounds() {
  const char* env = std::getenv("ROBOCLEAN_KILL_ROUNDS");
  return env != nullptr ? std::max(1, std::atoi(env)) : 50;
}

json get_json(httplib::Client& api, const std::string& path) {
  auto r = api.Get(path);
  return r && r->status == 200 ? json::parse(r->body, nullptr, false) : json();
}

TEST(CrashRecovery, KillNineUnderLoadLosesNothingAndAdoptsRunningTasks) {
  TempDir dir;
  SimServe cloud(dir, "13");
  json creds = cloud.wait_ready();
  ASSERT_TRUE(creds.contains("beehive_url")) << cloud.output();
  std::vector<std::string> serials;
  std::string config = cloud.neato_config(creds, serials) +
                       "[fleet]\npoll_interval = \"100ms\"\n[api]\nlisten = [\"127.0.0.1:0\"]\n"
                       "socket = \"" +
                       (dir / "api.sock") + "\"\n[paths]\nstate_dir = \"" + (dir / "state") +
                       "\"\n";
  const std::string config_path = dir.write("roboclean.toml", config);
  const int rounds = kill_rounds();
  std::mt19937 rng(2026);
  std::set<int64_t> acknowledged;
  std::map<int64_t, int64_t> running_at_kill;  // task -> robot, as the API said just before
  int adopted = 0, requeued = 0, finished_meanwhile = 0, kills_while_running = 0;
  const std::vector<int> zones = {60, 1, 2, 3, 4, 5, 6, 7};

  for (int round = 0; round < rounds; ++round) {
    DaemonProcess daemon(config_path, dir.path());
    ASSERT_THAT(daemon.start_ready(scaled(20s)), HasSubstr("READY=1"))
        << "round " << round << ": " << daemon.output();
    auto api = unix_client(dir / "api.sock");
    std::string token = whole_file(dir / "state/api-token");
    while (!token.empty() && token.back() == '\n')
      token.pop_back();

    // Everything acknowledged before the last kill is there, in a state that makes sense.
    json all = get_json(*api, "/api/v1/tasks?limit=100000");
    ASSERT_TRUE(all.is_array()) << daemon.output();
    std::map<int64_t, json> by_id;
    for (const json& t : all)
      by_id[t["id"].get<int64_t>()] = t;
    for (int64_t id : acknowledged)
      ASSERT_TRUE(by_id.contains(id)) << "round " << round << ": task " << id << " lost";
    std::set<int64_t> robots_running;
    for (const auto& [id, t] : by_id) {
      std::string state = t["state"];
      if (state == "running" || state == "allocated") {
        ASSERT_FALSE(t["robot"].is_null()) << t.dump();
      }
      if (state == "done") {
        ASSERT_FALSE(t["finished"].is_null()) << t.dump();
      }
      if (state == "running") {
        EXPECT_TRUE(robots_running.insert(t["robot"].get<int64_t>()).second)
            << "round " << round << ": robot " << t["robot"] << " holds two running tasks";
      }
    }
    // Once the robots have answered, what ran at the kill is adopted or re-queued.
    if (!running_at_kill.empty()) {
      const bool answered = eventually(
          [&] {
            json robots = get_json(*api, "/api/v1/robots");
            return robots.is_array() && std::all_of(robots.begin(), robots.end(), [](auto& r) {
                     return r["checking"] == false && r["online"] == true;
                   });
          },
          scaled(10s));
      ASSERT_TRUE(answered) << "round " << round
                            << ": the robots never answered after the restart\n"
                            << get_json(*api, "/api/v1/robots").dump() << "\n"
                            << daemon.output();
      for (const auto& [id, robot] : running_at_kill) {
        json t = get_json(*api, "/api/v1/tasks/" + std::to_string(id));
        std::string state = t["state"];
        if (state == "running" && t["robot"] == robot) {
          ++adopted;
        } else if (state == "done" && t["robot"] == robot) {
          ++finished_meanwhile;
        } else {
          ++requeued;
          ADD_FAILURE() << "round " << round << ": task " << id << " ran on robot " << robot
                        << " at the kill and was re-queued, not adopted: " << t.dump();
        }
      }
    }

    // A steady stream of tasks, then a kill at a seeded moment.
    std::mutex mutex;
    std::atomic<bool> stop{false};
    std::thread client([&] {
      auto c = unix_client(dir / "api.sock");
      c->set_connection_timeout(0, 200'000);
      size_t n = 0;
      while (!stop) {
        json body{{"zone", zones[n++ % zones.size()]}};
        auto r = c->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token}}, body.dump(),
                         "application/json");
        if (r && r->status == 201) {
          std::lock_guard lock(mutex);
          acknowledged.insert(json::parse(r->body)["id"].get<int64_t>());
        }
        std::this_thread::sleep_for(15ms);
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(100 + rng() % 500));
    running_at_kill.clear();
    json running = get_json(*api, "/api/v1/tasks?state=running");
    if (running.is_array()) {
      for (const json& t : running)
        running_at_kill[t["id"].get<int64_t>()] = t["robot"].get<int64_t>();
    }
    kills_while_running += running_at_kill.empty() ? 0 : 1;
    daemon.kill(SIGKILL);
    stop = true;
    client.join();
  }
  std::printf(
      "crash recovery: %d kill -9s (%d while tasks ran), %zu tasks acknowledged, 0 lost; "
      "running at a kill: %d adopted by their robot, %d found done by it, %d re-queued\n",
      rounds, kills_while_running, acknowledged.size(), adopted, finished_meanwhile, requeued);
  EXPECT_GT(kills_while_running, 0);
  // The sim's robots go on cleaning through every kill: each task that ran is adopted (or was
  // finished by its robot meanwhile), none is cleaned again.
  EXPECT_EQ(requeued, 0);
  EXPECT_GT(adopted, 0) << "no running task was ever adopted";
}

}  // namespace
}  // namespace roboclean::testing
