// The web dashboard in a real headless Chromium against the real robocleand on the simulator:
// it shows the fleet, goes live on the event stream, refuses a change without the token, and
// with it turns a spoken phrase into a task that the fleet then runs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <regex>

#include "tests/support/daemon_process.hpp"
#include "tests/support/headless_browser.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace roboclean::testing;
using namespace std::chrono_literals;

std::string config_text(const TempDir& dir) {
  return "config_version = 1\n[backend.simulator]\nmap = \"" + source_path("config/factory.map") +
         "\"\nstep_period = \"5ms\"\n"
         "[factory]\nzones_file = \"" +
         source_path("config/factory.zones.toml") +
         "\"\n[[zones]]\nid = 60\nname = \"Base corner\"\naliases = [\"by the first base\"]\n"
         "rect = [4, 6, 6, 8]\n"
         "[fleet]\npoll_interval = \"100ms\"\n"
         "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
         (dir / "api.sock") + "\"\nstatic_dir = \"" + source_path("dashboard") +
         "\"\n[paths]\nstate_dir = \"" + (dir / "state") + "\"\n";
}

class Dashboard : public ::testing::Test {
 protected:
  void SetUp() override {
    daemon_ = std::make_unique<DaemonProcess>(dir_.write("roboclean.toml", config_text(dir_)),
                                              dir_.path());
    std::string ready = daemon_->start_ready();
    ASSERT_THAT(ready, HasSubstr("READY=1")) << daemon_->output();
    std::smatch m;
    ASSERT_TRUE(std::regex_search(ready, m, std::regex("X_ROBOCLEAN_API=(http://[0-9.:]+)")));
    url_ = m[1].str() + "/";
  }
  std::string token() const {
    std::ifstream in(dir_ / "state/api-token");
    std::string t;
    in >> t;
    return t;
  }
  // `#id tbody` rows as text, cells joined by '|'.
  std::string rows_js(const std::string& table) const {
    return "[...document.querySelectorAll('#" + table +
           " tbody tr')].map(r => [...r.cells].map(c => c.textContent).join('|'))";
  }

  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::string url_;
};

TEST_F(Dashboard, ShowsTheFleetGoesLiveAndAddsASpokenTaskWithTheToken) {
  auto static_files = unix_client(dir_ / "api.sock")->Get("/js/main.js");
  ASSERT_TRUE(static_files);
  EXPECT_EQ(static_files->status, 200);
  EXPECT_THAT(static_files->get_header_value("Content-Security-Policy"),
              HasSubstr("default-src 'self'"));

  HeadlessBrowser browser(dir_ / "chromium-profile");
  std::string tab = browser.open(url_);
  ASSERT_TRUE(
      browser.wait_for(tab, "document.querySelectorAll('#robots tbody tr').length === 3", 15s))
      << browser.evaluate(tab, "document.body.innerText");
  json robots = browser.evaluate(tab, rows_js("robots"));
  EXPECT_THAT(robots[0].get<std::string>(), HasSubstr("1 Sim Botvac 1|idle|100 %"));
  EXPECT_EQ(browser.evaluate(tab, "document.getElementById('task-zone').options.length"), 9);
  EXPECT_THAT(
      browser.evaluate(tab, "document.getElementById('summary').textContent").get<std::string>(),
      HasSubstr("robots 3/3 online"));
  EXPECT_TRUE(browser.wait_for(tab, "document.getElementById('live').textContent === 'live'", 5s));
  // The map: 60x40 cells drawn on the canvas.
  EXPECT_EQ(browser.evaluate(tab, "document.getElementById('map').width % 60"), 0);

  // Without the token the API refuses, and the dashboard says why.
  auto submit = [&](const std::string& phrase) {
    browser.evaluate(tab, "document.getElementById('task-phrase').value = " + json(phrase).dump() +
                              "; document.getElementById('add-task').requestSubmit()");
  };
  submit("clean by the first base");
  ASSERT_TRUE(browser.wait_for(tab, "document.getElementById('message').className === 'bad'", 5s));
  EXPECT_THAT(
      browser.evaluate(tab, "document.getElementById('message').textContent").get<std::string>(),
      HasSubstr("Bearer"));

  browser.evaluate(tab, "document.getElementById('token').value = " + json(token()).dump() +
                            "; document.getElementById('token-form').requestSubmit()");
  submit("clean by the first base");
  ASSERT_TRUE(browser.wait_for(
      tab, "document.getElementById('message').textContent.includes('(task 1)')", 5s))
      << browser.evaluate(tab, "document.getElementById('message').textContent");
  // The task appears through the event stream and runs to the end on the simulator.
  ASSERT_TRUE(browser.wait_for(
      tab, rows_js("history") + ".some(r => r.startsWith('1|60 Base corner|done|1|'))", 20s))
      << browser.evaluate(tab, rows_js("history")).dump();
  json auctions = browser.evaluate(tab, rows_js("auctions"));
  ASSERT_GE(auctions.size(), 1u);
  EXPECT_THAT(auctions.back().get<std::string>(), ::testing::EndsWith("|1"));  // robot 1 won
}

}  // namespace
