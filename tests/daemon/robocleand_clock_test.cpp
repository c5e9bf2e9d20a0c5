// The real robocleand while the wall clock steps back an hour under it (libfaketime moves
// CLOCK_REALTIME alone, as NTP or an operator would): polls, auctions and the watchdog must carry
// on, because they run on the monotonic clock.
#include <dlfcn.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <link.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace roboclean::testing;
using namespace std::chrono_literals;

constexpr const char* kFaketime = "/usr/lib/x86_64-linux-gnu/faketime/libfaketime.so.1";

// A sanitizer runtime must come first among preloaded libraries: the one this test runs with
// (the same build as robocleand's), found among our own loaded objects.
std::string sanitizer_runtime() {
  std::string found;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* out) {
        std::string name = info->dlpi_name != nullptr ? info->dlpi_name : "";
        if (name.find("libasan.so") != std::string::npos ||
            name.find("libtsan.so") != std::string::npos) {
          *static_cast<std::string*>(out) = name;
          return 1;
        }
        return 0;
      },
      &found);
  return found;
}

// The "roboclean_polls_total" counter of a Prometheus text page, or -1.
double polls_total(const std::string& page) {
  std::smatch m;
  static const std::regex line(R"(\nroboclean_polls_total ([0-9.e+]+))");
  return std::regex_search(page, m, line) ? std::stod(m[1]) : -1;
}

class WallClockStep : public ::testing::Test {
 protected:
  json get(const std::string& path) {
    auto r = unix_client(dir_ / "api.sock")->Get(path);
    if (!r || r->status != 200) return {};
    return path == "/metrics" ? json(r->body) : json::parse(r->body);
  }
  std::string token() const {
    std::ifstream in(dir_ / "state/api-token");
    std::string t;
    in >> t;
    return t;
  }
  json post_task(const json& body) {
    auto r = unix_client(dir_ / "api.sock")
                 ->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token()}}, body.dump(),
                        "application/json");
    if (!r || r->status != 201) return {};
    return json::parse(r->body);
  }
  void set_offset(const std::string& spec) { std::ofstream(dir_ / "faketime") << spec << "\n"; }

  TempDir dir_;
};

TEST_F(WallClockStep, PollsAuctionsAndTheWatchdogCarryOnWhenTheWallClockStepsBackAnHour) {
  ASSERT_TRUE(std::filesystem::exists(kFaketime)) << kFaketime << ": install Debian's faketime";
  std::string config = "config_version = 1\n[backend.simulator]\nmap = \"" +
                       source_path("config/factory.map") +
                       "\"\nstep_period = \"10ms\"\n[factory]\nzones_file = \"" +
                       source_path("config/factory.zones.toml") +
                       "\"\n[[zones]]\nid = 60\nname = \"Mixer apron\"\nrect = [4, 4, 8, 8]\n"
                       "[fleet]\npoll_interval = \"100ms\"\n"
                       "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
                       (dir_ / "api.sock") + "\"\n[paths]\nstate_dir = \"" + (dir_ / "state") +
                       "\"\nlogs_dir = \"" + (dir_ / "logs") + "\"\n";
  set_offset("+0");
  std::string preload = kFaketime;
  if (std::string runtime = sanitizer_runtime(); !runtime.empty())
    preload = runtime + " " + preload;
  DaemonProcess daemon(dir_.write("roboclean.toml", config), dir_.path(),
                       {{"LD_PRELOAD", preload},
                        {"FAKETIME_TIMESTAMP_FILE", dir_ / "faketime"},
                        {"FAKETIME_NO_CACHE", "1"},
                        {"FAKETIME_DONT_FAKE_MONOTONIC", "1"},
                        {"WATCHDOG_USEC", "400000"}});  // a heartbeat every 200 ms
  ASSERT_THAT(daemon.start_ready(), HasSubstr("READY=1")) << daemon.output();
  ASSERT_TRUE(eventually([&] { return get("/api/v1/robots").size() == 3; }, 15s));

  json before = get("/api/v1/status");
  ASSERT_TRUE(before.contains("now")) << before.dump();
  set_offset("-1h");
  json after;
  ASSERT_TRUE(eventually(
      [&] {
        after = get("/api/v1/status");
        return after.contains("now") && after["now"] < before["now"];
      },
      5s))
      << "the wall clock did not step: " << before.dump() << " then " << after.dump();

  // The watchdog: heartbeats keep coming, about one per 200 ms.
  daemon.notify().clear();
  for (int i = 0; i < 5; ++i) {
    ASSERT_THAT(daemon.notify().wait_for("WATCHDOG=1", 2000ms), HasSubstr("WATCHDOG=1"))
        << "heartbeat " << i << " after the step did not come";
  }
  // Polling: the counter keeps rising.
  double polls = polls_total(get("/metrics").get<std::string>());
  ASSERT_GE(polls, 0);
  EXPECT_TRUE(
      eventually([&] { return polls_total(get("/metrics").get<std::string>()) >= polls + 6; }, 5s))
      << "polls stalled after the step";
  // Auctions: a new task is awarded and cleaned.
  json task = post_task({{"zone", 60}, {"priority", 1}});
  ASSERT_TRUE(task.contains("id")) << daemon.output();
  const std::string path = "/api/v1/tasks/" + std::to_string(task["id"].get<int64_t>());
  EXPECT_TRUE(eventually([&] { return get(path)["state"] == "done"; }, 60s))
      << get(path).dump() << daemon.output();
}

}  // namespace
