// The dashboard's zones, alerts and hygiene record in headless Chromium against the real
// robocleand on the simulator: a zone drawn on the floor with the mouse appears in
// /api/v1/zones, is edited by numbers and deleted after a confirmation; an allergen alert from an
// emulated sensor shows its spectrum against the class limits and is acknowledged with a note;
// `roboclean record export` then holds the finished task and the alert with its note.
// Screenshots go to <build>/test-artefacts/ (the paths are printed).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "tests/support/daemon_process.hpp"
#include "tests/support/headless_browser.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace roboclean::testing;
using namespace std::chrono_literals;

std::string base64_decode(const std::string& in) {
  static const std::string kDigits =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  uint32_t acc = 0;
  int bits = 0;
  for (char c : in) {
    auto v = kDigits.find(c);
    if (v == std::string::npos) continue;  // '=' and line breaks
    acc = (acc << 6) | uint32_t(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(char((acc >> bits) & 0xFF));
    }
  }
  return out;
}

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class ZonesAndAlertsDashboard : public ::testing::Test {
 protected:
  void start(const std::string& extra) {
    const std::string config =
        "config_version = 1\n[backend.simulator]\nmap = \"" + source_path("config/factory.map") +
        "\"\nstep_period = \"5ms\"\n" + extra + "[factory]\nzones_file = \"" +
        source_path("config/factory.zones.toml") +
        "\"\n[[zones]]\nid = 60\nname = \"Base corner\"\nrect = [4, 4, 8, 8]\n"
        "[fleet]\npoll_interval = \"100ms\"\n"
        "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
        (dir_ / "api.sock") + "\"\nstatic_dir = \"" + source_path("dashboard") +
        "\"\n[paths]\nstate_dir = \"" + (dir_ / "state") + "\"\nlogs_dir = \"" + (dir_ / "logs") +
        "\"\n";
    daemon_ = std::make_unique<DaemonProcess>(dir_.write("roboclean.toml", config), dir_.path());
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
  json get(const std::string& path) {
    auto r = unix_client(dir_ / "api.sock")->Get(path);
    if (!r || r->status != 200) return {};
    return json::parse(r->body, nullptr, false);
  }
  json zone(int64_t id) {
    for (const auto& z : get("/api/v1/zones"))
      if (z["id"] == id) return z;
    return nullptr;
  }
  // Opens the page at 1280x800 with the token set.
  std::string open(HeadlessBrowser& browser) {
    std::string tab = browser.open(url_);
    browser.call("Emulation.setDeviceMetricsOverride",
                 {{"width", 1280}, {"height", 800}, {"deviceScaleFactor", 1}, {"mobile", false}},
                 tab);
    EXPECT_TRUE(
        browser.wait_for(tab, "document.body && document.body.dataset.loaded === 'true'", 15s));
    browser.evaluate(tab, "document.getElementById('token').value = " + json(token()).dump() +
                              "; document.getElementById('token-form').requestSubmit()");
    return tab;
  }
  // A PNG of the element @p selector into <build>/test-artefacts/@p name; returns its path.
  std::string screenshot(HeadlessBrowser& browser, const std::string& tab,
                         const std::string& selector, const std::string& name) {
    json box = browser.evaluate(
        tab,
        "(() => { const e = document.querySelector(" + json(selector).dump() +
            "); e.scrollIntoView(); const r = e.getBoundingClientRect(); return {x: r.x + "
            "window.scrollX, y: r.y + window.scrollY, width: r.width, height: r.height}; })()");
    json shot = browser.call("Page.captureScreenshot",
                             {{"format", "png"},
                              {"captureBeyondViewport", true},
                              {"clip",
                               {{"x", box["x"]},
                                {"y", box["y"]},
                                {"width", box["width"]},
                                {"height", box["height"]},
                                {"scale", 1}}}},
                             tab);
    std::filesystem::path dir = std::filesystem::path(ROBOCLEAN_BINARY_DIR) / "test-artefacts";
    std::filesystem::create_directories(dir);
    std::string path = (dir / name).string();
    std::ofstream(path, std::ios::binary) << base64_decode(shot["data"].get<std::string>());
    std::cout << "screenshot: " << path << "\n";
    return path;
  }
  std::string message(HeadlessBrowser& browser, const std::string& tab) {
    return browser.evaluate(tab, "document.getElementById('message').textContent");
  }

  TempDir dir_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::string url_;
};

TEST_F(ZonesAndAlertsDashboard, AZoneDrawnOnTheFloorIsAddedEditedAndDeleted) {
  start("");
  HeadlessBrowser browser(dir_ / "chromium-profile");
  std::string tab = open(browser);
  ASSERT_TRUE(
      browser.wait_for(tab, "document.querySelectorAll('#zones tbody tr').length === 9", 10s));
  // Every zone with its rectangle as the API has it.
  EXPECT_EQ(browser.evaluate(tab,
                             "document.querySelector('#zones tr[data-zone=\"2\"]').cells[2]"
                             ".textContent"),
            "13 11 45 19");

  // Draw with the mouse from cell (20, 31) to cell (25, 34): Chromium turns it into pointer
  // events, snapped to cells on the page.
  browser.evaluate(tab, "document.getElementById('zone-draw').click()");
  json box = browser.evaluate(tab,
                              "(() => { const c = document.getElementById('map'); "
                              "c.scrollIntoView(); const r = c.getBoundingClientRect(); "
                              "return {x: r.x, y: r.y, w: r.width, h: r.height}; })()");
  auto at = [&](double cx, double cy) {
    return std::pair<double, double>{
        box["x"].get<double>() + (cx + 0.5) * box["w"].get<double>() / 60,
        box["y"].get<double>() + (cy + 0.5) * box["h"].get<double>() / 40};
  };
  auto mouse = [&](const char* type, std::pair<double, double> p) {
    browser.call("Input.dispatchMouseEvent",
                 {{"type", type},
                  {"x", p.first},
                  {"y", p.second},
                  {"button", "left"},
                  {"buttons", std::string(type) == "mouseReleased" ? 0 : 1},
                  {"clickCount", 1}},
                 tab);
  };
  mouse("mousePressed", at(20, 31));
  mouse("mouseMoved", at(22, 33));
  mouse("mouseMoved", at(25, 34));
  ASSERT_TRUE(browser.wait_for(tab, "!document.getElementById('zone-draft').hidden", 2s));
  mouse("mouseReleased", at(25, 34));
  ASSERT_TRUE(browser.wait_for(tab, "!document.getElementById('zone-form').hidden", 2s));
  EXPECT_EQ(browser.evaluate(tab,
                             "['zone-x0','zone-y0','zone-x1','zone-y1'].map(i => "
                             "document.getElementById(i).value).join(' ')"),
            "20 31 26 35");
  browser.evaluate(tab,
                   "document.getElementById('zone-name').value = 'Drawn dock';"
                   "document.getElementById('zone-aliases').value = 'by the drawn dock; dock 2'");
  screenshot(browser, tab, "main", "zones-drawing.png");
  browser.evaluate(tab, "document.getElementById('zone-form').requestSubmit()");
  ASSERT_TRUE(browser.wait_for(tab,
                               "document.getElementById('message').textContent"
                               ".startsWith('zone 61 added')",
                               5s))
      << message(browser, tab);
  json drawn = zone(61);
  ASSERT_FALSE(drawn.is_null());
  EXPECT_EQ(drawn["name"], "Drawn dock");
  EXPECT_EQ(drawn["rect"], json({20, 31, 26, 35}));
  EXPECT_EQ(drawn["aliases"], json({"by the drawn dock", "dock 2"}));

  // Edit by numbers: wider, renamed.
  ASSERT_TRUE(
      browser.wait_for(tab, "document.querySelector('#zones tr[data-zone=\"61\"]') !== null", 5s));
  browser.evaluate(tab,
                   "document.querySelector('#zones tr[data-zone=\"61\"] button').click();"
                   "document.getElementById('zone-x1').value = '29';"
                   "document.getElementById('zone-name').value = 'Drawn dock, wider';"
                   "document.getElementById('zone-form').requestSubmit()");
  ASSERT_TRUE(browser.wait_for(tab,
                               "document.getElementById('message').textContent"
                               ".startsWith('zone 61 changed')",
                               5s))
      << message(browser, tab);
  EXPECT_EQ(zone(61)["rect"], json({20, 31, 29, 35}));
  EXPECT_EQ(zone(61)["name"], "Drawn dock, wider");
  EXPECT_EQ(browser.evaluate(tab, "getComputedStyle(document.getElementById('zone-form')).display"),
            "none");  // closed after the save
  ASSERT_TRUE(browser.wait_for(
      tab,
      "document.querySelector('#zones tr[data-zone=\"61\"]').cells[2].textContent === "
      "'20 31 29 35'",
      5s));
  screenshot(browser, tab, "#zones-panel", "zones-panel.png");

  // A zone a running task needs: the delete is confirmed, refused by the API, and says why.
  auto busy = unix_client(dir_ / "api.sock")
                  ->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token()}},
                         R"({"zone": 3})", "application/json");
  ASSERT_TRUE(busy && busy->status == 201);
  auto remove = [&](int id) {
    std::string row =
        "document.querySelector('#zones tr[data-zone=\"" + std::to_string(id) + "\"]')";
    browser.evaluate(tab, row + ".querySelectorAll('button')[1].click()");
    ASSERT_TRUE(browser.wait_for(tab,
                                 row + ".querySelectorAll('button')[1].textContent === " +
                                     json("delete zone " + std::to_string(id) + "?").dump(),
                                 5s));
    browser.evaluate(tab, row + ".querySelectorAll('button')[1].click()");
  };
  remove(3);
  ASSERT_TRUE(browser.wait_for(tab, "document.getElementById('message').className === 'bad'", 5s));
  EXPECT_THAT(message(browser, tab), HasSubstr("task"));
  EXPECT_FALSE(zone(3).is_null());
  remove(61);
  ASSERT_TRUE(
      browser.wait_for(tab, "document.querySelector('#zones tr[data-zone=\"61\"]') === null", 5s));
  EXPECT_TRUE(zone(61).is_null());

  // Without a pointer: the rectangle typed into the same form.
  browser.evaluate(tab,
                   "document.getElementById('zone-numbers').click();"
                   "[['zone-x0', 40], ['zone-y0', 31], ['zone-x1', 42], ['zone-y1', 33]].forEach("
                   "([i, v]) => { document.getElementById(i).value = v; });"
                   "document.getElementById('zone-name').value = 'Typed dock';"
                   "document.getElementById('zone-form').requestSubmit()");
  ASSERT_TRUE(browser.wait_for(tab,
                               "document.getElementById('message').textContent"
                               ".startsWith('zone 62 added')",
                               5s))
      << message(browser, tab);
  EXPECT_EQ(zone(62)["rect"], json({40, 31, 42, 33}));

  // The same from the CLI: add, change by numbers (the rest kept), delete.
  const std::string cli = roboclean_binary() + " zones --socket " + (dir_ / "api.sock") +
                          " --token-file " + (dir_ / "state/api-token") + " ";
  CommandResult add = run_command(cli + "add --rect 30 31 33 33 --name 'CLI dock' 2>&1");
  ASSERT_EQ(add.exit_code, 0) << add.output;
  EXPECT_THAT(add.output, HasSubstr("zone 63 added: CLI dock"));
  CommandResult set = run_command(cli + "set 60 --rect 4 4 9 9 2>&1");
  ASSERT_EQ(set.exit_code, 0) << set.output;
  EXPECT_EQ(zone(60)["rect"], json({4, 4, 9, 9}));
  EXPECT_EQ(zone(60)["name"], "Base corner");
  CommandResult bad = run_command(cli + "set 60 --rect 4 4 900 9 2>&1");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr("HTTP 400"));
  CommandResult del = run_command(cli + "delete 63 2>&1");
  EXPECT_EQ(del.exit_code, 0) << del.output;
  EXPECT_TRUE(zone(63).is_null());
}

TEST_F(ZonesAndAlertsDashboard, AnAlertShowsItsSpectrumIsAcknowledgedWithANoteAndIsInTheRecord) {
  // Peanut flour on zone 60 next to robot 1's base; robot 1 carries an emulated NIRONE.
  start(
      "[[backend.simulator.spills]]\nmaterial = \"peanut_flour\"\nrect = [4, 4, 8, 8]\n"
      "[[sensors]]\nid = \"nir-r1\"\ntransport = \"emulated\"\nrobot = 1\nmodel = \"" +
      source_path("config/nir/allergen-model.json") + "\"\nemulator_library = \"" +
      source_path("config/nir") + "\"\nscan_interval = \"15ms\"\npriority = 0\n" +
      "deadline = \"10m\"\n");
  HeadlessBrowser browser(dir_ / "chromium-profile");
  std::string tab = open(browser);
  auto task = unix_client(dir_ / "api.sock")
                  ->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token()}},
                         R"({"zone": 60, "note": "=spill check"})", "application/json");
  ASSERT_TRUE(task && task->status == 201);
  ASSERT_TRUE(
      browser.wait_for(tab, "document.querySelectorAll('#alerts tbody tr').length > 0", 30s))
      << daemon_->output();
  // The spectrum and the limits, drawn as SVG.
  browser.evaluate(tab, "document.querySelector('#alerts tbody tr button').click()");
  ASSERT_TRUE(browser.wait_for(tab, "document.querySelector('#alerts svg.spectrum polyline')", 5s))
      << browser.evaluate(tab, "document.getElementById('alerts').innerText");
  EXPECT_GT(browser
                .evaluate(tab,
                          "document.querySelector('#alerts svg.spectrum polyline')"
                          ".getAttribute('points').split(' ').length")
                .get<int>(),
            20);
  EXPECT_THAT(browser.evaluate(tab, "document.querySelector('#alerts svg.limits').textContent")
                  .get<std::string>(),
              HasSubstr("limit"));
  screenshot(browser, tab, "#alerts-panel", "alert-spectrum.png");

  // The sensor may raise another alert meanwhile: wait until this one's row is drawn, and
  // submit its own form.
  json open_alert = get("/api/v1/alerts?open=true")[0];
  const std::string note = "Swabbed, ATP 12 RLU, released 06:40";
  const std::string field = "document.getElementById('ack-note-" + open_alert["id"].dump() + "')";
  ASSERT_TRUE(browser.wait_for(tab, field + " !== null", 5s))
      << browser.evaluate(tab, "document.getElementById('alerts').innerText");
  browser.evaluate(
      tab, field + ".value = " + json(note).dump() + "; " + field + ".form.requestSubmit()");
  ASSERT_TRUE(browser.wait_for(tab,
                               "document.getElementById('message').textContent"
                               ".includes('acknowledged')",
                               5s))
      << message(browser, tab);
  json acked = get("/api/v1/alerts/" + open_alert["id"].dump());
  EXPECT_EQ(acked["acknowledged_note"], note);
  EXPECT_FALSE(acked["acknowledged_by"].get<std::string>().empty());
  // The history shows who and the note.
  browser.evaluate(tab, "document.getElementById('alert-history-box').open = true");
  ASSERT_TRUE(browser.wait_for(
      tab, "document.getElementById('alert-history').innerText.includes(" + json(note).dump() + ")",
      10s));
  screenshot(browser, tab, "#alerts-panel", "alert-history.png");

  // Both tasks (the operator's and the allergen one) finish; then the export has them.
  ASSERT_TRUE(eventually(
      [&] {
        json t = get("/api/v1/tasks?state=done");
        return t.is_array() && t.size() >= 2;
      },
      30s));
  const std::string csv = dir_ / "record.csv";
  CommandResult r = run_command(roboclean_binary() + " record export --socket " +
                                (dir_ / "api.sock") + " --format csv -o " + csv + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("written to " + csv));
  std::string text = read_whole(csv);
  EXPECT_THAT(text, ::testing::StartsWith("record,id,time,zone,zone_name,zone_rect,robot,outcome"));
  // Whichever robot finished it: the allergen task suspended robot 1's run, which recontracting
  // may have moved to a free robot.
  EXPECT_THAT(text, ::testing::ContainsRegex(
                        ",60,Base corner,4 4 8 8,[123],done,operator,unix-socket,'=spill check,"));
  EXPECT_THAT(text, HasSubstr(",done,allergen,,"));
  EXPECT_THAT(text, HasSubstr("\r\nalert," + open_alert["id"].dump() + ","));
  EXPECT_THAT(text, HasSubstr(",acknowledged,"));
  EXPECT_THAT(text, HasSubstr("\"" + note + "\""));
  EXPECT_FALSE(std::filesystem::exists(csv + ".part"));

  // JSON, one record per page: the pages are joined into one document.
  const std::string js = dir_ / "record.json";
  r = run_command(roboclean_binary() + " record export --socket " + (dir_ / "api.sock") +
                  " --format json --page 1 -o " + js + " 2>&1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  json doc = json::parse(read_whole(js), nullptr, false);
  ASSERT_TRUE(doc.is_object()) << read_whole(js);
  ASSERT_GE(doc["records"].size(), 3u);
  // The acknowledged alert (the sensor may have raised more while the zone waited).
  json alert;
  for (const json& rec : doc["records"])
    if (rec["record"] == "alert" && rec["id"] == open_alert["id"]) alert = rec;
  ASSERT_TRUE(alert.is_object()) << doc.dump();
  EXPECT_EQ(alert["acknowledged_note"], note);
  EXPECT_GT(alert["spectrum"]["absorbance"].size(), 20u);
  EXPECT_THAT(r.output, HasSubstr("page(s)"));

  CommandResult bad = run_command(roboclean_binary() + " record export --socket " +
                                  (dir_ / "api.sock") + " --from yesterday 2>&1");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.output, HasSubstr("from:"));
}

}  // namespace
