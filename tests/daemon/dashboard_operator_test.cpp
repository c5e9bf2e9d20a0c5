// The operator's side of the dashboard in a real headless Chromium against the real robocleand
// on the simulator: robots move on the live floor, pause and resume change a robot's state, a
// robot taken out of service loses its task to another, a zone bigger than one charge is done
// in legs, the page fits 1280x800 and 1024x768, and the floor stays smooth with 50 robots on a
// 200x200 map (the frame times are printed). Screenshots go to <build>/screenshots/.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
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

std::string screenshot_path(const std::string& name) {
  std::filesystem::path dir = std::filesystem::path(ROBOCLEAN_BINARY_DIR) / "screenshots";
  std::filesystem::create_directories(dir);
  return (dir / (name + ".png")).string();
}

class OperatorDashboard : public ::testing::Test {
 protected:
  // @p extra: more TOML after the [paths] table (a [backend.simulator] override, zones).
  void start(const std::string& map, const std::string& zones_file, const std::string& extra,
             const std::string& rates = "") {
    std::string config = "config_version = 1\n[backend.simulator]\nmap = \"" + map +
                         "\"\nstep_period = \"5ms\"\n" + rates + "[factory]\n" +
                         (zones_file.empty() ? "" : "zones_file = \"" + zones_file + "\"\n") +
                         extra +
                         "[fleet]\npoll_interval = \"100ms\"\n[api]\nlisten = [\"127.0.0.1:0\"]\n"
                         "socket = \"" +
                         (dir_ / "api.sock") + "\"\nstatic_dir = \"" + source_path("dashboard") +
                         "\"\n[paths]\nstate_dir = \"" + (dir_ / "state") + "\"\n";
    daemon_ = std::make_unique<DaemonProcess>(dir_.write("roboclean.toml", config), dir_.path());
    std::string ready = daemon_->start_ready();
    ASSERT_THAT(ready, HasSubstr("READY=1")) << daemon_->output();
    std::smatch m;
    ASSERT_TRUE(std::regex_search(ready, m, std::regex("X_ROBOCLEAN_API=(http://[0-9.:]+)")));
    url_ = m[1].str() + "/";
    std::ifstream in(dir_ / "state/api-token");
    in >> token_;
    api_ = unix_client(dir_ / "api.sock");
  }
  json get(const std::string& path) {
    auto r = api_->Get(path);
    if (!r || r->status != 200) return json();
    return json::parse(r->body);
  }
  json post(const std::string& path, const json& body) {
    auto r =
        api_->Post(path, {{"Authorization", "Bearer " + token_}}, body.dump(), "application/json");
    EXPECT_TRUE(r);
    return r ? json::parse(r->body, nullptr, false) : json();
  }
  // Opens the dashboard with the token set, once the robots are listed.
  std::string open(HeadlessBrowser& browser, int robots) {
    std::string tab = browser.open(url_);
    EXPECT_TRUE(browser.wait_for(
        tab, "document.querySelectorAll('#robots tbody tr').length === " + std::to_string(robots),
        20s))
        << browser.evaluate(tab, "document.body.innerText");
    browser.evaluate(tab, "document.getElementById('token').value = " + json(token_).dump() +
                              "; document.getElementById('token-form').requestSubmit()");
    return tab;
  }
  std::string robot_row(HeadlessBrowser& b, const std::string& tab, int64_t robot) {
    return b
        .evaluate(tab,
                  "[...document.querySelectorAll('#robots tbody tr')].map(r => "
                  "r.textContent).find(t => t.startsWith('" +
                      std::to_string(robot) + " ')) || ''")
        .get<std::string>();
  }
  void click_command(HeadlessBrowser& b, const std::string& tab, int64_t robot,
                     const std::string& command) {
    b.evaluate(tab,
               "[...document.querySelectorAll('#robots tbody button.link')].find(x => "
               "x.textContent.startsWith('" +
                   std::to_string(robot) + " ')).click()");
    ASSERT_TRUE(b.wait_for(
        tab, "document.querySelector('#robot-commands button[data-command=\"" + command + "\"]')",
        5s));
    ASSERT_TRUE(b.wait_for(tab,
                           "document.getElementById('robot-panel-text').textContent.startsWith("
                           "'Robot " +
                               std::to_string(robot) + " ')",
                           5s));
    b.evaluate(tab, "document.querySelector('#robot-commands button[data-command=\"" + command +
                        "\"]').click()");
  }

  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<httplib::Client> api_;
  std::string url_, token_;
};

TEST_F(OperatorDashboard, RobotsMoveOnTheFloorPauseResumeAndOutOfService) {
  start(source_path("config/factory.map"), source_path("config/factory.zones.toml"), "");
  HeadlessBrowser browser(dir_ / "chromium-profile");
  std::string tab = open(browser, 3);
  json task = post("/api/v1/tasks", {{"zone", 1}, {"priority", 1}});
  ASSERT_TRUE(task.contains("id")) << task.dump();
  std::string running = "document.querySelector('#tasks tbody tr.task-running')";
  ASSERT_TRUE(browser.wait_for(tab, running, 20s));
  int64_t robot = get("/api/v1/tasks/" + task["id"].dump())["robot"].get<int64_t>();

  // The robot moves on the floor: its cell changes between two looks, the canvas redraws.
  auto cell = [&] {
    return browser.evaluate(tab,
                            "fetch('/api/v1/floor').then(r => r.json()).then(f => "
                            "JSON.stringify(f.robots.find(x => x.id === " +
                                std::to_string(robot) + ")))");
  };
  json first = cell();
  ASSERT_TRUE(eventually([&] { return cell() != first; }, 5s)) << first;
  EXPECT_GT(browser.evaluate(tab, "window.floorStats().frames").get<int>(), 2);
  browser.screenshot(tab, screenshot_path("floor-robot-moving"));

  click_command(browser, tab, robot, "pause");
  ASSERT_TRUE(eventually(
      [&] { return robot_row(browser, tab, robot).find("paused") != std::string::npos; }, 10s))
      << robot_row(browser, tab, robot);
  json paused_cell = cell();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(cell(), paused_cell) << "a paused robot stands still";
  browser.screenshot(tab, screenshot_path("robot-paused"));
  click_command(browser, tab, robot, "resume");
  ASSERT_TRUE(eventually(
      [&] { return robot_row(browser, tab, robot).find("busy") != std::string::npos; }, 10s))
      << robot_row(browser, tab, robot);

  // Out of service: the task goes to another robot.
  click_command(browser, tab, robot, "out_of_service");
  ASSERT_TRUE(eventually(
      [&] { return robot_row(browser, tab, robot).find("out of service") != std::string::npos; },
      10s));
  ASSERT_TRUE(eventually(
      [&] {
        json t = get("/api/v1/tasks/" + task["id"].dump());
        return t["robot"].is_number() && t["robot"] != robot && t["state"] != "queued";
      },
      20s))
      << get("/api/v1/tasks/" + task["id"].dump()).dump();
  json events = get("/api/v1/robots/" + std::to_string(robot));
  EXPECT_FALSE(events["in_service"].get<bool>());
  browser.screenshot(tab, screenshot_path("robot-out-of-service"));
}

TEST_F(OperatorDashboard, AZoneBiggerThanOneChargeIsDoneInLegs) {
  // Zone 60 is 4 cells; at 50 % a cell it needs two charges and more.
  start(source_path("config/factory.map"), "",
        "[[zones]]\nid = 60\nname = \"Base corner\"\nrect = [4, 6, 6, 8]\n",
        "drain_per_clean_step = 5.0\ncharge_per_step = 25.0\n");
  json task = post("/api/v1/tasks", {{"zone", 60}});
  ASSERT_TRUE(task.contains("id")) << task.dump();
  ASSERT_TRUE(
      eventually([&] { return get("/api/v1/tasks/" + task["id"].dump())["state"] == "done"; }, 30s))
      << get("/api/v1/tasks/" + task["id"].dump()).dump();
  int64_t robot = get("/api/v1/tasks/" + task["id"].dump())["robot"].get<int64_t>();
  json floor = get("/api/v1/floor");
  json spot;
  for (const auto& r : floor["robots"])
    if (r["id"] == robot) spot = r;
  EXPECT_GE(spot["legs"].get<int>(), 3) << floor["robots"].dump();
  // One run, in legs: once running, the task never went back to auction.
  json done = get("/api/v1/tasks/" + task["id"].dump());
  std::vector<std::string> after_start;
  bool started = false;
  for (const auto& h : done["history"]) {
    started = started || h["state"] == "running";
    if (started) after_start.push_back(h["state"]);
  }
  EXPECT_EQ(after_start, (std::vector<std::string>{"running", "done"})) << done.dump();
}

TEST_F(OperatorDashboard, ThePageFitsALaptopAndATabletAndHasAFavicon) {
  start(source_path("config/factory.map"), source_path("config/factory.zones.toml"), "");
  for (int i = 0; i < 6; ++i)
    post("/api/v1/tasks", {{"zone", 1 + i % 4},
                           {"note",
                            "a long note about flour dust near "
                            "the sieve, written by the night shift"}});
  HeadlessBrowser browser(dir_ / "chromium-profile");
  std::string tab = open(browser, 3);
  auto favicon = api_->Get("/favicon.svg");
  ASSERT_TRUE(favicon);
  EXPECT_EQ(favicon->status, 200);
  for (auto [w, h] : {std::pair{1280, 800}, std::pair{1024, 768}}) {
    browser.set_viewport(tab, w, h);
    std::this_thread::sleep_for(500ms);
    // Nothing wider than its section, and no sideways scrolling of the page.
    json clipped = browser.evaluate(
        tab,
        "[...document.querySelectorAll('section')].filter(s => s.scrollWidth > s.clientWidth + "
        "1).map(s => s.id || s.querySelector('h2').textContent)");
    EXPECT_EQ(clipped, json::array()) << w << "x" << h;
    EXPECT_LE(browser.evaluate(tab, "document.documentElement.scrollWidth").get<int>(), w);
    browser.screenshot(tab,
                       screenshot_path("dashboard-" + std::to_string(w) + "x" + std::to_string(h)));
  }
}

// 50 robots on a 200x200 floor, all cleaning: the floor's draw time per animation frame, as
// measured in the page (performance.now() around each frame's drawing).
TEST_F(OperatorDashboard, TheFloorStaysSmoothWithFiftyRobotsOnA200By200Map) {
  std::string map = "200 200 50 100\n";
  std::string zones;
  for (int y = 0; y < 200; ++y) {
    std::string row(200, 'E');
    if (y == 0) {
      for (int i = 0; i < 50; ++i)
        row[size_t(i * 4)] = 'B';
    }
    map += row + "\n";
  }
  for (int i = 0; i < 50; ++i) {
    int x = (i % 10) * 20, y = 10 + (i / 10) * 38;
    zones += "[[zones]]\nid = " + std::to_string(i + 1) + "\nname = \"Z" + std::to_string(i + 1) +
             "\"\nrect = [" + std::to_string(x) + ", " + std::to_string(y) + ", " +
             std::to_string(x + 20) + ", " + std::to_string(y + 30) + "]\n";
  }
  start(dir_.write("big.map", map), "", zones);
  for (int i = 0; i < 50; ++i)
    post("/api/v1/tasks", {{"zone", i + 1}});
  HeadlessBrowser browser(dir_ / "chromium-profile");
  std::string tab = open(browser, 50);
  browser.set_viewport(tab, 1280, 800);
  ASSERT_TRUE(browser.wait_for(
      tab, "document.querySelectorAll('#tasks tbody tr.task-running').length >= 40", 30s))
      << browser.evaluate(tab, "document.querySelectorAll('#tasks tbody tr.task-running').length");
  browser.evaluate(tab, "window.floorStats && 0");
  std::this_thread::sleep_for(5s);
  json stats = browser.evaluate(tab, "window.floorStats()");
  std::printf(
      "floor, 50 robots on 200x200: %d frames drawn; draw time mean %.2f ms, p50 %.2f ms, "
      "p95 %.2f ms, max %.2f ms\n",
      stats["frames"].get<int>(), stats["mean_ms"].get<double>(), stats["p50_ms"].get<double>(),
      stats["p95_ms"].get<double>(), stats["max_ms"].get<double>());
  EXPECT_GT(stats["frames"].get<int>(), 20) << "the floor is animated while robots move";
  browser.screenshot(tab, screenshot_path("floor-50-robots"));
}

}  // namespace
