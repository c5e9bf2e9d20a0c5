// load_config: the shipped examples, drop-in merging, every error with its place, secrets.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>

#include "daemon/config/config_load.hpp"
#include "daemon/config/config_reader.hpp"
#include "daemon/config/secrets.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using namespace roboclean;
using namespace roboclean::config;

std::string source(const std::string& rel) {
  return std::string(ROBOCLEAN_SOURCE_DIR) + "/" + rel;
}

const char* kMinimal = R"(config_version = 1
[backend.simulator]
map = "%MAP%"
[factory]
zones_file = "%ZONES%"
)";

std::string minimal() {
  std::string s = kMinimal;
  s.replace(s.find("%MAP%"), 5, source("config/factory.map"));
  s.replace(s.find("%ZONES%"), 7, source("config/factory.zones.toml"));
  return s;
}

LoadOptions options(const roboclean::testing::TempDir& dir, const std::string& main) {
  LoadOptions o;
  o.path = main;
  o.env.state_directory = dir / "state";
  return o;
}

TEST(Config, ShippedSimulatorExampleLoads) {
  roboclean::testing::TempDir dir;
  auto c = load_config(options(dir, source("config/roboclean.sim.toml")));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->backend, BackendKind::Simulator);
  EXPECT_EQ(c->factory_map->robot_count, 3);
  EXPECT_EQ(c->zones.size(), 8u);
  EXPECT_EQ(c->schedule.size(), 2u);
  EXPECT_EQ(c->schedule[0].minutes, (std::vector<int32_t>{6 * 60, 14 * 60, 22 * 60}));
  EXPECT_EQ(c->simulator.step_period, Duration{100});
  EXPECT_EQ(c->api.listen, std::vector<Endpoint>{Endpoint::tcp("127.0.0.1", 8377)});
  EXPECT_EQ(c->state_dir, dir / "state");
  EXPECT_EQ(c->api.token_file, dir / "state/api-token");
  EXPECT_TRUE(c->api.socket.empty());
  ASSERT_EQ(c->simulator.spills.size(), 1u);
  EXPECT_EQ(c->simulator.spills[0].material, "peanut_flour");
  EXPECT_EQ(c->simulator.spills[0].rect, (roboclean::Rect{8, 15, 13, 17}));
  ASSERT_EQ(c->sensors.size(), 3u);
  const auto& s = c->sensors[0];
  EXPECT_EQ(s.name, "nir-robot-1");
  EXPECT_EQ(s.transport, roboclean::nir::SensorTransport::Emulated);
  EXPECT_EQ(s.robot, roboclean::RobotId{1});
  EXPECT_EQ(s.model_path, source("config/nir/allergen-model.json"));
  EXPECT_EQ(s.emulator_library, source("config/nir"));
  EXPECT_EQ(s.consecutive, 3);
  EXPECT_EQ(s.scan_interval, Duration{500});
  EXPECT_FALSE(s.warm_up);  // emulated: no lamp warm-up unless configured
  EXPECT_EQ(s.priority, 0);
  EXPECT_EQ(s.deadline, Duration{15 * 60'000});
  EXPECT_TRUE(s.allergens.contains("peanut_flour"));
}

TEST(Config, ShippedNeatoExampleLoadsWithItsCredential) {
  roboclean::testing::TempDir dir;
  dir.write("creds/neato-password", "s3cret-pw\n", 0400);
  LoadOptions o = options(dir, source("config/roboclean.neato.toml"));
  o.env.credentials_directory = dir / "creds";
  o.env.runtime_directory = dir / "run";
  auto c = load_config(o);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->backend, BackendKind::Neato);
  EXPECT_EQ(c->neato.password.reveal(), "s3cret-pw");
  EXPECT_EQ(c->neato.zones.size(), 1u);
  EXPECT_EQ(c->poll_interval, Duration{60'000});
  EXPECT_EQ(c->api.socket, dir / "run/api.sock");
  EXPECT_TRUE(c->send_robots_home_on_stop);
  EXPECT_THAT(describe(*c), Not(HasSubstr("s3cret")));
}

TEST(Config, ShippedValetudoExampleLoadsWithItsCredential) {
  roboclean::testing::TempDir dir;
  dir.write("creds/valetudo-1", "horse-staple\n", 0400);
  LoadOptions o = options(dir, source("config/roboclean.valetudo.toml"));
  o.env.credentials_directory = dir / "creds";
  o.env.runtime_directory = dir / "run";
  auto c = load_config(o);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->backend, BackendKind::Valetudo);
  ASSERT_EQ(c->valetudo.robots.size(), 2u);
  EXPECT_EQ(c->valetudo.robots[0].url, "http://10.20.0.51");
  EXPECT_EQ(c->valetudo.robots[0].password.reveal(), "horse-staple");
  EXPECT_EQ(c->valetudo.robots[0].calibration.size(), 4u);
  EXPECT_EQ(c->valetudo.robots[0].map_id, "853");
  EXPECT_TRUE(c->valetudo.robots[1].password.empty());
  EXPECT_TRUE(c->valetudo.follow_state);
  EXPECT_EQ(c->poll_interval, Duration{5'000});
  EXPECT_THAT(describe(*c), HasSubstr("backend: valetudo, 2 robots"));
  EXPECT_THAT(describe(*c), Not(HasSubstr("horse-staple")));
}

TEST(Config, ValetudoMistakesAreLocated) {
  roboclean::testing::TempDir dir;
  const std::string text = R"(config_version = 1
[backend]
kind = "valetudo"
[[backend.valetudo.robots]]
url = "10.20.0.51"
calibration = [[1, 1, 100, 100], [5, 5, 300, 300], [9, 9, 500, 500]]
[[backend.valetudo.robots]]
url = "http://10.20.0.52"
calibration = [[1, 1, 100, 100], [5, 5]]
[[backend.valetudo.robots]]
url = "http://10.20.0.53"
password_file = "pw"
calibration = [[1, 1, 100, 100], [5, 1, 300, 100]]
[backend.valetudo]
follow_state = "yes"
[factory]
map = ")" + source("config/factory.map") +
                           "\"\n";
  dir.write("pw", "x\n", 0400);
  auto c = load_config(options(dir, dir.write("v.toml", text)));
  ASSERT_FALSE(c);
  const std::string& e = c.error().message;
  EXPECT_THAT(e, HasSubstr("backend.valetudo.robots[0].url: must be an http:// URL"));
  EXPECT_THAT(e, HasSubstr("v.toml:6:15: backend.valetudo.robots[0].calibration: calibration "
                           "points lie on one line"));
  EXPECT_THAT(e, HasSubstr("backend.valetudo.robots[1].calibration[1]: must be [grid x, grid y, "
                           "robot x, robot y]"));
  EXPECT_THAT(e, HasSubstr("backend.valetudo.robots[2].username: missing: a password is set"));
  EXPECT_THAT(e, HasSubstr("backend.valetudo.robots[2].calibration: calibration needs three or "
                           "more points, got 2"));
  EXPECT_THAT(e, HasSubstr("v.toml:15:16: backend.valetudo.follow_state: must be true or false"));
}

TEST(Config, NeatoBackendPollsAtTheCloudsPaceUnlessTold) {
  roboclean::testing::TempDir dir;
  dir.write("pw", "s3cret-pw\n", 0400);
  const std::string neato = R"(config_version = 1
[backend]
kind = "neato"
[backend.neato]
email = "a@b.c"
password_file = "pw"
robots = ["OPS01234-ABCDEF012345", "OPS01234-ABCDEF012346", "OPS01234-ABCDEF012347"]
[factory]
map = ")" + source("config/factory.map") +
                            "\"\n";
  auto c = load_config(options(dir, dir.write("neato.toml", neato)));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->poll_interval, Duration{60'000});  // not the simulator's 1 s
  auto told = load_config(
      options(dir, dir.write("told.toml", neato + "[fleet]\npoll_interval = \"45s\"\n")));
  ASSERT_TRUE(told) << told.error().message;
  EXPECT_EQ(told->poll_interval, Duration{45'000});
  auto sim = load_config(options(dir, dir.write("sim.toml", minimal())));
  ASSERT_TRUE(sim) << sim.error().message;
  EXPECT_EQ(sim->poll_interval, Duration{1'000});
}

TEST(Config, TheShippedSerialConsoleExampleLoads) {
  roboclean::testing::TempDir dir;
  auto c = load_config(options(dir, source("config/roboclean.neato-serial.toml")));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->backend, BackendKind::NeatoSerial);
  ASSERT_EQ(c->neato_serial.robots.size(), 2u);
  EXPECT_EQ(c->neato_serial.robots[0].start, (Cell{3, 7}));
  EXPECT_EQ(c->neato_serial.robots[1].device, "usb:2108");
  EXPECT_FALSE(c->neato_serial.robots[1].start);
  EXPECT_EQ(c->neato_serial.watchdog, Duration{10'000});
}

TEST(Config, SerialConsoleMistakesAreNamedWhereTheyAre) {
  roboclean::testing::TempDir dir;
  const std::string map = source("config/factory.map");
  auto with = [&](const std::string& robots, const std::string& extra = "") {
    return "config_version = 1\n[backend]\nkind = \"neato_serial\"\n" + robots +
           "[factory]\nmap = \"" + map + "\"\n" + extra;
  };
  auto errors = [&](const std::string& text) {
    auto c = load_config(options(dir, dir.write("serial.toml", text)));
    return c ? std::string() : c.error().message;
  };
  EXPECT_THAT(errors(with("")), HasSubstr("backend.neato_serial.robots: missing"));
  EXPECT_THAT(errors(with("[[backend.neato_serial.robots]]\ndevice = \"usb:zz\"\n")),
              HasSubstr("serial.toml:5:10: backend.neato_serial.robots[0].device"));
  EXPECT_THAT(errors(with("[[backend.neato_serial.robots]]\ndevice = \"/dev/ttyACM0\"\n"
                          "start = [5, 5]\n")),
              HasSubstr("backend.neato_serial.robots[0].start (5, 5) is not a base"));
  EXPECT_THAT(errors(with("[[backend.neato_serial.robots]]\ndevice = \"/dev/ttyACM0\"\n"
                          "start = \"3,7\"\n")),
              HasSubstr("serial.toml:6:9: backend.neato_serial.robots[0].start: must be [x, y]"));
  EXPECT_THAT(errors(with("[[backend.neato_serial.robots]]\ndevice = \"/dev/ttyACM0\"\n"
                          "[backend.neato_serial]\nwatchdog = \"2s\"\n")),
              HasSubstr("less than three status polls"));
}

TEST(Config, DropInsOverrideInLexicalOrderAndMergeZonesById) {
  roboclean::testing::TempDir dir;
  std::string main = dir.write("roboclean.toml", minimal() + "[fleet]\npoll_interval = \"5s\"\n");
  dir.write("conf.d/20-late.toml", "[fleet]\npoll_interval = \"3s\"\n");
  dir.write("conf.d/10-early.toml",
            "[fleet]\npoll_interval = \"9s\"\nbid_timeout = \"750ms\"\n"
            "[[zones]]\nid = 30\nname = \"Dock\"\nrect = [50, 30, 60, 40]\n");
  dir.write("conf.d/30-zone.toml",
            "[[zones]]\nid = 30\nname = \"Dock B\"\nrect = [50, 30, 55, 40]\n");
  dir.write("conf.d/notes.txt", "not toml at all [[[");
  auto c = load_config(options(dir, main));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->poll_interval, Duration{3000});
  EXPECT_EQ(c->bid_timeout, Duration{750});
  EXPECT_EQ(c->files.size(), 4u);
  ASSERT_EQ(c->zones.size(), 9u);
  EXPECT_EQ(c->zones.back().name, "Dock B");
  EXPECT_EQ(c->zones.back().rect.x1, 55);
}

TEST(Config, EveryErrorIsReportedWithFileLineColumnAndKey) {
  roboclean::testing::TempDir dir;
  std::string main = dir.write("roboclean.toml", minimal() + R"(
[fleet]
poll_intervl = "1s"
bid_timeout = 5
[[schedule]]
zone = "nowhere"
at = ["25:00"]
[api]
listen = ["127.0.0.1:99999"]
[log]
level = "loud"
)");
  dir.write("conf.d/10.toml", "[stop]\nsend_robots_home = \"yes\"\n");
  auto c = load_config(options(dir, main));
  ASSERT_FALSE(c);
  const std::string& m = c.error().message;
  EXPECT_THAT(m, HasSubstr(main + ":8:1: fleet.poll_intervl: unknown key"));
  EXPECT_THAT(m, HasSubstr(main + ":9:15: fleet.bid_timeout: must be a duration"));
  EXPECT_THAT(m, HasSubstr(main + ":11:8: schedule[0].zone: no zone \"nowhere\""));
  EXPECT_THAT(m, HasSubstr(main + ":12:6: schedule[0].at: \"25:00\" is not a time of day"));
  EXPECT_THAT(m, HasSubstr(main + ":14:10: api.listen: \"127.0.0.1:99999\" is not HOST:PORT"));
  EXPECT_THAT(m, HasSubstr(main + ":16:9: log.level: \"loud\" is not one of"));
  EXPECT_THAT(m, HasSubstr(dir / "conf.d/10.toml" + ":2:20: stop.send_robots_home: must be true"));
  EXPECT_EQ(std::count(m.begin(), m.end(), '\n'), 6) << m;
}

TEST(Config, PreemptMinGainIsADurationOfTenMinutesUnlessSet) {
  roboclean::testing::TempDir dir;
  auto plain = load_config(options(dir, source("config/roboclean.sim.toml")));
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->preempt.min_gain, std::chrono::minutes(10));  // docs/allocation.md
  EXPECT_THAT(describe(*plain), HasSubstr("only when that saves 10m"));
  auto set = load_config(
      options(dir, dir.write("set.toml", minimal() + "[fleet]\npreempt_min_gain = \"0s\"\n")));
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ(set->preempt.min_gain, Duration{0});  // urgent work stops a run whenever sooner
  EXPECT_THAT(describe(*set), Not(HasSubstr("saves")));
  const std::string bad = dir.write("bad.toml", minimal() + "[fleet]\npreempt_min_gain = 600\n");
  auto refused = load_config(options(dir, bad));
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message, HasSubstr("fleet.preempt_min_gain: must be a duration"));
}

TEST(Config, SpillRectBeyondAnyMapIsRejectedNotWrapped) {
  roboclean::testing::TempDir dir;
  std::string main = dir.write("roboclean.toml", minimal() + R"(
[[backend.simulator.spills]]
material = "peanut_flour"
rect = [4294967304, 15, 4294967309, 17]
)");
  auto c = load_config(options(dir, main));
  ASSERT_FALSE(c);
  EXPECT_THAT(c.error().message,
              HasSubstr(main + ":9:8: backend.simulator.spills[0].rect: 4294967304 is out of "
                               "range: coordinates are 0..10000"));
}

TEST(Config, SyntaxErrorsInDropInsAreReported) {
  roboclean::testing::TempDir dir;
  std::string main = dir.write("roboclean.toml", minimal());
  dir.write("conf.d/10.toml", "[fleet\nstrategy = 1\n");
  auto c = load_config(options(dir, main));
  ASSERT_FALSE(c);
  EXPECT_THAT(c.error().message, HasSubstr(dir / "conf.d/10.toml" + ":1:"));
}

TEST(Config, VersionIsRequiredAndChecked) {
  roboclean::testing::TempDir dir;
  std::string text = minimal();
  text.replace(0, text.find('\n'), "config_version = 2");
  auto c = load_config(options(dir, dir.write("a.toml", text)));
  ASSERT_FALSE(c);
  EXPECT_THAT(c.error().message,
              HasSubstr("a.toml:1:18: config_version: version 2 is not supported"));
  text.replace(0, text.find('\n'), "# no version");
  c = load_config(options(dir, dir.write("b.toml", text)));
  ASSERT_FALSE(c);
  EXPECT_THAT(c.error().message, HasSubstr("config_version: missing"));
}

TEST(Config, SecretFilesReadableByOthersAreRefusedWithTheirPath) {
  roboclean::testing::TempDir dir;
  std::string open_file = dir.write("pw-open", "hunter2\n", 0644);
  std::string group_file = dir.write("pw-group", "hunter2\n", 0640);
  std::string private_file = dir.write("pw-private", "hunter2\n", 0600);
  auto refused = read_secret(SecretRef{"", open_file}, "");
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().message, HasSubstr(open_file + ": readable by group or others"));
  EXPECT_THAT(refused.error().message, HasSubstr("0644"));
  EXPECT_THAT(refused.error().message, Not(HasSubstr("hunter2")));
  EXPECT_FALSE(read_secret(SecretRef{"", group_file}, ""));
  auto ok = read_secret(SecretRef{"", private_file}, "");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->reveal(), "hunter2");

  std::string neato = R"(config_version = 1
[backend]
kind = "neato"
[backend.neato]
email = "a@b.c"
password_file = "pw-open"
)";
  auto c = load_config(options(dir, dir.write("neato.toml", neato)));
  ASSERT_FALSE(c);
  EXPECT_THAT(c.error().message,
              HasSubstr("neato.toml:6:17: backend.neato.password_file: " + open_file));
}

TEST(Config, ParsesDurationsAndTimes) {
  EXPECT_EQ(parse_duration("250ms"), Duration{250});
  EXPECT_EQ(parse_duration("1h30m"), Duration{5'400'000});
  EXPECT_EQ(parse_duration("5"), std::nullopt);
  EXPECT_EQ(parse_duration("5 s"), std::nullopt);
  EXPECT_EQ(parse_duration("-5s"), std::nullopt);
  EXPECT_EQ(parse_time_of_day("06:30"), 390);
  EXPECT_EQ(parse_time_of_day("24:00"), std::nullopt);
  EXPECT_EQ(parse_time_of_day("6:30"), std::nullopt);
}

}  // namespace
