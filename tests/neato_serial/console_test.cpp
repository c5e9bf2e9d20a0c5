// The console against a scripted robot on a pty: one command at a time with the gaps the
// firmware needs, a silent robot's timeout without its late answer taken for the next command,
// and a robot unplugged and plugged back in, found again by its USB ids.
#include "neato_serial/console.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "neato_serial/console_device.hpp"
#include "tests/neato_serial/pty_robot.hpp"
#include "tests/support/temp_dir.hpp"

namespace roboclean::neato_serial {
namespace {

using namespace std::chrono_literals;
using testing::PtyRobot;
using testing::RobotAnswer;
namespace fs = std::filesystem;

// Answers the status commands as a D7 does; "Slow..." commands after 450 ms.
std::optional<RobotAnswer> d7(const std::string& command) {
  if (command == "GetCharger" || command == "SlowGetCharger") {
    return RobotAnswer{PtyRobot::frame("GetCharger", {"Label,Value", "FuelPercent,71",
                                                      "ChargingActive,0", "ExtPwrPresent,1"}),
                       command == "SlowGetCharger" ? 450ms : 0ms};
  }
  if (command == "GetErr") {
    return RobotAnswer{PtyRobot::frame("GetErr", {"Error", "200 - (UI_ERROR_NONE)"})};
  }
  if (command == "Chatter") {  // answers, then keeps talking
    return RobotAnswer{PtyRobot::frame("Chatter", {}) + std::string(20000, 'x')};
  }
  if (command == "Runaway") return RobotAnswer{"Runaway\r\n" + std::string(6000, 'x')};
  if (command.rfind("TestMode", 0) == 0 || command.rfind("SetMotor", 0) == 0) {
    return RobotAnswer{PtyRobot::frame(command, {})};
  }
  return RobotAnswer{"Unknown Cmd: '" + command + "'\r\n\x1a"};
}

class ConsoleTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_FALSE(robot_.path().empty()) << "no pty"; }
  ConsoleTiming timing(Duration timeout = Duration(3000)) {
    ConsoleTiming t;
    t.timeout = timeout;
    return t;
  }
  SystemClock clock_;
  PtyRobot robot_{d7};
};

TEST_F(ConsoleTest, ACommandGetsItsReply) {
  TtyTransport tty(robot_.path(), clock_);
  Console console(tty, clock_, timing());
  auto r = console.run("GetCharger");
  ASSERT_TRUE(r) << r.error().message;
  auto charger = parse_charger(*r);
  ASSERT_TRUE(charger) << charger.error().message;
  EXPECT_EQ(charger->fuel_percent, 71);
  EXPECT_TRUE(charger->external_power);
}

TEST_F(ConsoleTest, CommandsFromTwoThreadsGoOneAtATimeWithTheFirmwaresGaps) {
  TtyTransport tty(robot_.path(), clock_);
  Console console(tty, clock_, timing());
  auto work = [&](const char* command) {
    for (int i = 0; i < 4; ++i)
      EXPECT_TRUE(console.run(command)) << command;
  };
  std::thread a(work, "GetCharger"), b(work, "GetErr");
  a.join();
  b.join();
  ASSERT_TRUE(console.run("TestMode On"));
  ASSERT_TRUE(console.run("SetMotor LWheelDisable RWheelDisable"));
  auto seen = robot_.exchanges();
  ASSERT_EQ(seen.size(), 10u);
  for (size_t i = 1; i < seen.size(); ++i) {
    auto gap = seen[i].came - seen[i - 1].answered;
    EXPECT_GE(gap, seen[i - 1].command == "TestMode On" ? 150ms : 50ms)
        << "command " << i << " (" << seen[i].command << ") came too soon";
  }
}

TEST_F(ConsoleTest, ASilentRobotTimesOutAndItsLateReplyIsNotTakenForTheNextCommand) {
  TtyTransport tty(robot_.path(), clock_);
  Console console(tty, clock_, timing(Duration(300)));
  auto slow = console.run("SlowGetCharger");
  ASSERT_FALSE(slow);
  EXPECT_EQ(slow.error().code, Errc::Timeout);
  EXPECT_NE(slow.error().message.find("SlowGetCharger: no complete reply"), std::string::npos);
  // The late GetCharger answer comes while GetErr waits for its own (sent at 350 ms, answered
  // at 450 ms, given up at 650 ms).
  auto next = console.run("GetErr");
  ASSERT_TRUE(next) << next.error().message;
  EXPECT_EQ(next->echo, "GetErr");
  EXPECT_TRUE(parse_errors(*next));
}

TEST_F(ConsoleTest, AnUnknownCommandIsRefusedAndABadLineIsNeverSent) {
  TtyTransport tty(robot_.path(), clock_);
  Console console(tty, clock_, timing());
  auto unknown = console.run("GetRobotPos Raw");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, Errc::Rejected);
  for (const char* bad :
       {"GetCharger\nSetMotor LWheelDist 9000 RWheelDist 9000 Speed 300", " GetCharger", ""}) {
    auto r = console.run(bad);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::Invalid);
  }
  EXPECT_EQ(robot_.exchanges().size(), 1u) << "only GetRobotPos reached the robot";
}

TEST_F(ConsoleTest, ADeviceThatNeverStopsTalkingGetsAFreshSession) {
  TtyTransport tty(robot_.path(), clock_);
  ConsoleTiming t = timing(Duration(1000));
  t.max_reply = 4096;
  Console console(tty, clock_, t);
  auto runaway = console.run("Runaway");
  ASSERT_FALSE(runaway);
  EXPECT_EQ(runaway.error().code, Errc::Protocol);
  EXPECT_NE(runaway.error().message.find("longer than 4096 bytes"), std::string::npos);
  ASSERT_TRUE(console.run("Chatter"));
  // 20 KB of chatter after it: refused in fresh sessions until it ends, then answers again
  // (what is left of it on the echo's line is dropped).
  bool refused = false;
  std::optional<ConsoleReply> answer;
  for (int attempt = 0; attempt < 20 && !answer; ++attempt) {
    std::this_thread::sleep_for(20ms);
    auto r = console.run("GetErr");
    if (r) answer = *r;
    refused =
        refused || (!r && r.error().message.find("sends without being asked") != std::string::npos);
  }
  EXPECT_TRUE(refused);
  ASSERT_TRUE(answer) << "the console never recovered";
  EXPECT_EQ(answer->echo, "GetErr");
  EXPECT_GE(tty.session(), 3u) << "opened anew after each runaway";
}

// A fake sysfs: the robot's USB device (2108:780c) behind tty @p name, and a serial adapter of
// another vendor at ttyACM0 that must not be taken for it.
void plug_in(const testing::TempDir& dir, const std::string& name, const std::string& pts) {
  auto usb = [&](const std::string& dev, const char* vendor, const char* product) {
    std::string base = "sys/devices/usb1/" + dev;
    dir.write(base + "/idVendor", std::string(vendor) + "\n");
    dir.write(base + "/idProduct", std::string(product) + "\n");
    fs::create_directories(dir / (base + "/" + dev + ":1.0"));
    return dir / (base + "/" + dev + ":1.0");
  };
  std::string other = usb("1-1", "1a86", "7523");
  std::string neato = usb("1-2", "2108", "780c");
  fs::create_directories(dir / "sys/class/tty/ttyACM0");
  fs::create_directories(dir / ("sys/class/tty/" + name));
  fs::create_directories(dir / "dev");
  std::error_code ec;
  fs::create_directory_symlink(other, dir / "sys/class/tty/ttyACM0/device", ec);
  fs::create_directory_symlink(neato, dir / ("sys/class/tty/" + name + "/device"), ec);
  fs::create_symlink(pts, dir / ("dev/" + name), ec);
}

void unplug(const testing::TempDir& dir, const std::string& name) {
  fs::remove_all(dir / ("sys/class/tty/" + name));
  fs::remove(dir / ("dev/" + name));
}

TEST_F(ConsoleTest, ARobotUnpluggedAndPluggedBackIsFoundByItsUsbIdsAndReopened) {
  testing::TempDir dir;
  plug_in(dir, "ttyACM1", robot_.path());
  auto device = ConsoleDevice::parse("usb:2108:780c");
  ASSERT_TRUE(device) << device.error().message;
  ConsoleTransport link(*device, clock_, dir / "sys", dir / "dev");
  Console console(link, clock_, timing(Duration(500)));
  ASSERT_TRUE(console.run("GetCharger"));
  EXPECT_EQ(link.session(), 1u);

  robot_.unplug();
  unplug(dir, "ttyACM1");
  auto lost = console.run("GetCharger");
  ASSERT_FALSE(lost);
  EXPECT_TRUE(lost.error().code == Errc::Transport || lost.error().code == Errc::Timeout)
      << lost.error().message;
  auto gone = console.run("GetCharger");
  ASSERT_FALSE(gone);
  EXPECT_EQ(gone.error().code, Errc::NotFound) << gone.error().message;

  PtyRobot back(d7);  // plugged in again, as another ttyACM
  ASSERT_FALSE(back.path().empty());
  plug_in(dir, "ttyACM2", back.path());
  auto again = console.run("GetCharger");
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(link.session(), 2u);
  EXPECT_EQ(back.exchanges().size(), 1u);
}

TEST(ConsoleDevice, ASpecIsAPathOrUsbIds) {
  auto path = ConsoleDevice::parse("/dev/serial/by-id/usb-Neato_Robotics_USB_v2-if00");
  ASSERT_TRUE(path);
  EXPECT_EQ(path->describe(), "tty /dev/serial/by-id/usb-Neato_Robotics_USB_v2-if00");
  auto any = ConsoleDevice::parse("usb:2108");
  ASSERT_TRUE(any);
  EXPECT_EQ(any->vendor, kNeatoVendor);
  EXPECT_FALSE(any->product);
  for (const char* bad : {"ttyACM0", "", "usb:", "usb:xyz", "usb:2108:", "usb:12345"}) {
    auto r = ConsoleDevice::parse(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().code, Errc::Invalid);
  }
}

TEST(ConsoleDevice, TheTtyOfTheRightUsbDeviceIsFound) {
  testing::TempDir dir;
  plug_in(dir, "ttyACM3", "/dev/null");
  auto tty = find_usb_tty(0x2108, 0x780c, dir / "sys", dir / "dev");
  ASSERT_TRUE(tty) << tty.error().message;
  EXPECT_EQ(*tty, dir / "dev/ttyACM3");
  EXPECT_EQ(*find_usb_tty(0x2108, std::nullopt, dir / "sys", dir / "dev"), dir / "dev/ttyACM3");
  auto other = find_usb_tty(0x2108, 0x780b, dir / "sys", dir / "dev");
  ASSERT_FALSE(other);
  EXPECT_EQ(other.error().code, Errc::NotFound);
  EXPECT_NE(other.error().message.find("2108:780b"), std::string::npos);
}

}  // namespace
}  // namespace roboclean::neato_serial
