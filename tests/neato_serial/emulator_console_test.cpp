// The console layer against the emulated Botvac on a pty (roboclean sim serial's server): every
// reply the emulator gives parses, wheel moves show in the odometry, the scan sees the floor,
// and a pulled cable is a lost device. Also `roboclean sim serial` as a user runs it.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "agents/factory_map.hpp"
#include "neato_serial/console.hpp"
#include "neato_serial/console_device.hpp"
#include "simulator_backend/botvac/botvac_server.hpp"
#include "tests/support/bundled_map.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/sim_serve.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::neato_serial {
namespace {

using namespace std::chrono_literals;

using testing::bundled_factory_map;

class EmulatedBotvac : public ::testing::Test {
 protected:
  void SetUp() override {
    sim::BotvacServerOptions options;
    options.time_scale = 4.0;
    options.scan_time = Duration(20);
    auto server = sim::BotvacServer::open_pty(map_, options);
    ASSERT_TRUE(server) << server.error().message;
    server_ = std::move(*server);
    tty_ = std::make_unique<TtyTransport>(server_->path(), clock_);
    console_ = std::make_unique<Console>(*tty_, clock_);
  }
  ConsoleReply run(const std::string& command) {
    auto r = console_->run(command);
    EXPECT_TRUE(r) << command << ": " << r.error().message;
    return r.value_or(ConsoleReply{});
  }

  FactoryMap map_ = bundled_factory_map();
  SystemClock clock_;
  std::unique_ptr<sim::BotvacServer> server_;
  std::unique_ptr<TtyTransport> tty_;
  std::unique_ptr<Console> console_;
};

TEST_F(EmulatedBotvac, EveryStatusReplyParses) {
  auto version = parse_version(run("GetVersion"));
  ASSERT_TRUE(version) << version.error().message;
  EXPECT_EQ(version->model, "BotVacD7Connected");
  EXPECT_EQ(version->serial_mac, "40bd32000001");
  EXPECT_EQ(version->software, "4.5.3.189");
  auto charger = parse_charger(run("GetCharger"));
  ASSERT_TRUE(charger) << charger.error().message;
  EXPECT_TRUE(charger->external_power) << "it starts on its base";
  auto errors = parse_errors(run("GetErr"));
  ASSERT_TRUE(errors) << errors.error().message;
  EXPECT_FALSE(errors->error || errors->alert);
  auto sensors = parse_digital_sensors(run("GetDigitalSensors"));
  ASSERT_TRUE(sensors) << sensors.error().message;
  EXPECT_TRUE(sensors->on_dock_power);
  EXPECT_FALSE(sensors->bumped);
  EXPECT_TRUE(parse_motors(run("GetMotors LeftWheel RightWheel")));
}

TEST_F(EmulatedBotvac, AWheelMoveShowsInTheOdometryAndTheScanSeesTheFloor) {
  run("TestMode On");
  run("SetLDSRotation On");
  auto scan = parse_lds_scan(run("GetLDSScan"));
  ASSERT_TRUE(scan) << scan.error().message;
  EXPECT_GT(scan->valid_count(), 300);
  auto before = parse_motors(run("GetMotors LeftWheel RightWheel"));
  ASSERT_TRUE(before);
  EXPECT_TRUE(run("SetMotor LWheelDist 300 RWheelDist 300 Speed 300").lines.empty());
  bool moved = testing::eventually(
      [&] {
        auto m = parse_motors(run("GetMotors LeftWheel RightWheel"));
        return m && m->left_mm - before->left_mm >= 290;
      },
      5s);
  EXPECT_TRUE(moved);
  auto charger = parse_charger(run("GetCharger"));
  ASSERT_TRUE(charger);
  EXPECT_FALSE(charger->external_power) << "off its base";
  auto refused = run("SetMotor LWheelDist 300 RWheelDist 300");
  EXPECT_EQ(refused.lines, std::vector<std::string>{"SetMotor: a wheel move needs Speed"});
}

TEST_F(EmulatedBotvac, APulledCableIsALostDevice) {
  run("GetCharger");
  server_->unplug();
  auto lost = console_->run("GetCharger");
  ASSERT_FALSE(lost);
  EXPECT_TRUE(lost.error().code == Errc::Transport || lost.error().code == Errc::Timeout)
      << lost.error().message;
}

TEST_F(EmulatedBotvac, TheProbePassesAReadyRobotAndNamesWhatIsWrongWithALiftedOne) {
  const std::string probe =
      testing::roboclean_binary() + " neato-serial probe " + server_->path() + " --lds-wait 100";
  auto ready = testing::run_command(probe);
  EXPECT_EQ(ready.exit_code, 0) << ready.output;
  EXPECT_NE(ready.output.find("identity   BotVacD7Connected, software 4.5.3.189"),
            std::string::npos)
      << ready.output;
  EXPECT_NE(ready.output.find("scanner    turning at 5.02 Hz"), std::string::npos) << ready.output;
  EXPECT_NE(ready.output.find("every check passed"), std::string::npos);
  server_->with_robot([](sim::BotvacBody& body, sim::BotvacConsole& console) {
    body.set_lifted(true);
    EXPECT_FALSE(console.test_mode()) << "the probe handed the robot back to its firmware";
    EXPECT_FALSE(body.lds_rotating());
  });
  auto lifted = testing::run_command(probe);
  EXPECT_EQ(lifted.exit_code, 1) << lifted.output;
  EXPECT_NE(lifted.output.find("errors     PROBLEM: error UI_ERROR_PICKED_UP (257)"),
            std::string::npos)
      << lifted.output;
  EXPECT_NE(lifted.output.find("wheels DROPPED"), std::string::npos) << lifted.output;
  EXPECT_NE(lifted.output.find("2 problem(s) above"), std::string::npos) << lifted.output;
  server_->with_robot([](sim::BotvacBody& body, sim::BotvacConsole&) {
    EXPECT_EQ(body.left_position_mm(), 0) << "the probe never moved the wheels";
  });
}

TEST(SimSerialCommand, ServesAConsoleBehindTheLinkUntilStopped) {
  testing::TempDir dir;
  std::string link = dir / "botvac";
  {
    testing::RobocleanChild child(
        dir / "sim.log", {"sim", "serial", "--map", testing::source_path("config/factory.map"),
                          "--robot", "2", "--link", link, "--drop", "50,33,120"});
    ASSERT_TRUE(testing::eventually([&] { return std::filesystem::is_symlink(link); }, 10s))
        << testing::whole_file(dir / "sim.log");
    SystemClock clock;
    auto device = ConsoleDevice::parse(link);
    ASSERT_TRUE(device);
    ConsoleTransport transport(*device, clock);
    Console console(transport, clock);
    auto version = console.run("GetVersion");
    ASSERT_TRUE(version) << version.error().message;
    EXPECT_EQ(parse_version(*version)->serial_mac, "40bd32000002");
    auto drops = console.run("GetAnalogSensors");
    ASSERT_TRUE(drops) << drops.error().message;
    EXPECT_EQ(parse_analog_sensors(*drops)->drop_left_mm, 12) << "the drop is elsewhere";
    EXPECT_NE(testing::whole_file(dir / "sim.log").find("a drop of 120 mm at cell 50,33"),
              std::string::npos);
    EXPECT_NE(testing::whole_file(dir / "sim.log").find("Botvac console of robot 2 on /dev/pts/"),
              std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)))
      << "the link goes when the emulator stops";
  auto bad = testing::run_command(testing::roboclean_binary() + " sim serial --map " +
                                  testing::source_path("config/factory.map") + " --robot 9");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("robot 9: the map has 3 bases"), std::string::npos) << bad.output;
  auto on_base = testing::run_command(testing::roboclean_binary() + " sim serial --map " +
                                      testing::source_path("config/factory.map") + " --drop 3,7");
  EXPECT_NE(on_base.exit_code, 0);
  EXPECT_NE(on_base.output.find("--drop: cell 3,7 is a charge base"), std::string::npos)
      << on_base.output;
}

}  // namespace
}  // namespace roboclean::neato_serial
