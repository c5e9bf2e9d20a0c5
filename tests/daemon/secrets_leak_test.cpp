// No secret leaves robocleand: the real daemon at log level trace, on the Neato backend against
// `roboclean sim serve`, cleans a zone; then neither its output (stderr, as the journal gets it),
// nor /metrics, /api/v1/status, /robots, /tasks, /auctions, nor the files it wrote (the
// database with its event log, the logs), nor
// what it prints when it crashes, holds the Neato password, a robot's secret key or the API
// token, raw, hex or base64. (Cassettes are covered by tests/neato_client/cassette_secrets_test.)
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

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

std::string hex(const std::string& s, bool upper) {
  static constexpr char kLower[] = "0123456789abcdef", kUpper[] = "0123456789ABCDEF";
  const char* d = upper ? kUpper : kLower;
  std::string out;
  for (unsigned char c : s) {
    out += d[c >> 4];
    out += d[c & 15];
  }
  return out;
}

std::string base64(const std::string& s) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < s.size(); i += 3) {
    uint32_t v =
        uint32_t(uint8_t(s[i])) << 16 | uint32_t(uint8_t(s[i + 1])) << 8 | uint8_t(s[i + 2]);
    for (int k = 18; k >= 0; k -= 6)
      out += kAlphabet[(v >> k) & 63];
  }
  // The unpadded prefix is enough to find the value inside longer base64 text.
  return out;
}

// The forms a secret could leak in: as is, as hex of its bytes, as base64.
std::vector<std::string> forms(const std::string& secret) {
  return {secret, hex(secret, false), hex(secret, true), base64(secret)};
}

TEST(Secrets, NoSecretReachesLogsApiMetricsFilesOrCrashOutput) {
  TempDir dir;
  SimServe cloud(dir, "11");
  json creds = cloud.wait_ready();
  ASSERT_TRUE(creds.contains("beehive_url")) << cloud.output();
  dir.write("ca.pem", creds["ca_pem"].get<std::string>());
  std::string password = creds["password"].get<std::string>();
  dir.write("neato-password", password + "\n", 0600);
  std::vector<std::string> serials;
  std::map<std::string, std::string> secrets{{"the Neato password", password}};
  for (const auto& r : creds["robots"]) {
    serials.push_back(r["serial"]);
    secrets["secret key of " + r["serial"].get<std::string>()] = r["secret_key"];
  }
  std::string config =
      "config_version = 1\n[backend]\nkind = \"neato\"\n[backend.neato]\n"
      "beehive_url = \"" +
      creds["beehive_url"].get<std::string>() + "\"\nnucleo_url = \"" +
      creds["nucleo_url"].get<std::string>() + "\"\nemail = \"" +
      creds["email"].get<std::string>() + "\"\npassword_file = \"" + (dir / "neato-password") +
      "\"\nca_file = \"" + (dir / "ca.pem") + "\"\nrobots = " + json(serials).dump() +
      "\ncreate_boundaries = true\n[factory]\nmap = \"" + source_path("config/factory.map") +
      "\"\nzones_file = \"" + source_path("config/factory.zones.toml") +
      "\"\n[[zones]]\nid = 60\nname = \"Base corner\"\nrect = [4, 6, 6, 8]\n"
      "[fleet]\npoll_interval = \"200ms\"\n"
      "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
      (dir / "api.sock") + "\"\n[paths]\nstate_dir = \"" + (dir / "state") + "\"\nlogs_dir = \"" +
      (dir / "logs") +
      "\"\n"
      // Everything the daemon can say: a secret in a trace line is a leak too.
      "[log]\nlevel = \"trace\"\n";
  DaemonProcess daemon(dir.write("roboclean.toml", config), dir.path());
  ASSERT_THAT(daemon.start_ready(10s), HasSubstr("READY=1")) << daemon.output();
  std::string token = whole_file(dir / "state/api-token");
  while (!token.empty() && token.back() == '\n')
    token.pop_back();
  ASSERT_FALSE(token.empty());
  secrets["the API token"] = token;

  auto api = unix_client(dir / "api.sock");
  auto get = [&](const std::string& path) {
    auto r = api->Get(path);
    return r ? r->body : std::string();
  };
  ASSERT_TRUE(eventually(
      [&] {
        json robots = json::parse(get("/api/v1/robots"), nullptr, false);
        return robots.is_array() && robots.size() == serials.size() &&
               std::all_of(robots.begin(), robots.end(),
                           [](const json& r) { return r["online"] == true; });
      },
      15s))
      << daemon.output();
  // A clean through the cloud: logins, signed robot calls, a zone on the robot's floor plan.
  auto posted = api->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token}},
                          json{{"zone", 60}, {"priority", 0}}.dump(), "application/json");
  ASSERT_TRUE(posted && posted->status == 201) << (posted ? posted->body : "no reply");
  std::string task = "/api/v1/tasks/" + std::to_string(json::parse(posted->body)["id"].get<int>());
  ASSERT_TRUE(
      eventually([&] { return json::parse(get(task), nullptr, false)["state"] == "done"; }, 30s))
      << get(task).substr(0, 2000);
  // And a refused request with a wrong token, which is logged.
  auto refused = api->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token + "x"}},
                           R"({"zone": 60})", "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 401);

  std::map<std::string, std::string> places{
      {"/metrics", get("/metrics")},
      {"/api/v1/status", get("/api/v1/status")},
      {"/api/v1/robots", get("/api/v1/robots")},
      {"/api/v1/tasks", get("/api/v1/tasks")},
      {"/api/v1/auctions", get("/api/v1/auctions")},
  };
  EXPECT_THAT(places["/metrics"], HasSubstr("roboclean_"));  // the pages are really there
  EXPECT_THAT(places["/api/v1/status"], HasSubstr("neato"));

  // A crash: what a fatal signal makes it print (LimitCORE=0 in the unit: no core file).
  size_t before_crash = daemon.output().size();
  daemon.kill(SIGSEGV);
  int code = daemon.wait();
  EXPECT_NE(code, 0);
  places["output after the crash"] = daemon.output().substr(before_crash);
  places["robocleand's output (stderr: the journal)"] = daemon.output();
  EXPECT_THAT(places["robocleand's output (stderr: the journal)"], HasSubstr(" debug "));
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir / "state")) {
    if (entry.is_regular_file() && entry.path().filename() != "api-token")
      places[entry.path().string()] = whole_file(entry.path().string());
  }
  if (std::filesystem::exists(dir / "logs")) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(dir / "logs"))
      if (entry.is_regular_file())
        places[entry.path().string()] = whole_file(entry.path().string());
  }
  ASSERT_GE(places.size(), 8u);  // the pages, the output, the database at least
  size_t checked = 0;
  for (const auto& [name, secret] : secrets) {
    ASSERT_GE(secret.size(), 8u) << name;
    for (const auto& form : forms(secret)) {
      for (const auto& [place, text] : places) {
        EXPECT_EQ(text.find(form), std::string::npos)
            << name << " (as " << form << ") in " << place;
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 4u * 4u * 8u);
}

}  // namespace
