// The emulated Botvac: its body (wheel moves, bumps, wheel drop, battery, the scanner ray cast
// on the map) and its console's rules (TestMode, prefixes, refusals, the firmware's own cleans).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "agents/factory_map.hpp"
#include "simulator_backend/botvac/botvac_console.hpp"

namespace roboclean::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// 10 x 6 cells (3.3 m x 2 m), the base at (1,2) against an obstacle column at x = 0, and a
// wall block at x = 7.
FactoryMap hall() {
  auto map = parse_factory_map(
      "10 6 1 0\n"
      "OEEEEEEOEE\n"
      "OEEEEEEOEE\n"
      "OBEEEEEOEE\n"
      "OEEEEEEOEE\n"
      "OEEEEEEEEE\n"
      "OEEEEEEEEE\n",
      "hall");
  EXPECT_TRUE(map) << map.error().message;
  return *map;
}

class Botvac : public ::testing::Test {
 protected:
  std::string say(const std::string& line) { return console_.answer(line); }
  // The reply's rows (between the echo and the end mark).
  std::vector<std::string> rows(const std::string& line) {
    std::string reply = say(line);
    EXPECT_EQ(reply.back(), '\x1a') << line;
    std::vector<std::string> out;
    size_t at = reply.find("\r\n") + 2;
    for (size_t nl; (nl = reply.find("\r\n", at)) != std::string::npos; at = nl + 2)
      out.push_back(reply.substr(at, nl - at));
    return out;
  }
  void run_for(double emulated_seconds) {
    for (int i = 0; i < int(emulated_seconds * 10); ++i)
      console_.advance(Duration(100));
  }

  FactoryMap map_ = hall();
  BodyConfig config_ = [] {
    BodyConfig c;
    c.slip = 0.0;  // exact odometry unless a test asks for slip
    return c;
  }();
  BotvacBody body_{map_.grid, map_.grid.bases()[0], config_};
  BotvacConsole console_{body_, BotvacIdentity{}, {Duration(60'000), Duration(10'000)}};
};

TEST_F(Botvac, StartsOnItsBaseFacingOutAndCharging) {
  EXPECT_DOUBLE_EQ(body_.pose().x, 1.5 * kCellMm);
  EXPECT_DOUBLE_EQ(body_.pose().y, 2.5 * kCellMm);
  EXPECT_DOUBLE_EQ(body_.pose().theta, 0.0) << "towards +x, away from the obstacle column";
  EXPECT_TRUE(body_.on_base());
  body_.set_charge(50);
  run_for(10);
  EXPECT_GT(body_.charge(), 50.5);
  auto charger = rows("GetCharger");
  EXPECT_NE(std::find(charger.begin(), charger.end(), "ExtPwrPresent,1"), charger.end());
  EXPECT_NE(std::find(charger.begin(), charger.end(), "ChargingActive,1"), charger.end());
}

TEST_F(Botvac, WheelMovesNeedTestModeAndDriveAndTurnAsCommanded) {
  EXPECT_EQ(rows("SetMotor LWheelDist 500 RWheelDist 500 Speed 200"),
            std::vector<std::string>{"SetMotor needs TestMode On"});
  EXPECT_TRUE(rows("t on").empty()) << "a unique prefix is the command";
  EXPECT_TRUE(console_.test_mode());
  EXPECT_TRUE(rows("SetMotor LWheelDist 500 RWheelDist 500 Speed 200").empty());
  run_for(3);
  EXPECT_NEAR(body_.pose().x, 1.5 * kCellMm + 500, 1.0);
  EXPECT_EQ(body_.left_position_mm(), 500);
  EXPECT_FALSE(body_.on_base());
  // A quarter turn left: each wheel pi * 248 / 4 mm.
  ASSERT_TRUE(rows("SetMotor LWheelDist -195 RWheelDist 195 Speed 150").empty());
  run_for(3);
  EXPECT_NEAR(body_.pose().theta, kPi / 2, 0.01);
  EXPECT_NEAR(body_.pose().x, 1.5 * kCellMm + 500, 1.0) << "turned in place";
}

TEST_F(Botvac, AZeroMoveIsIgnoredAndOnlyDisablingTheWheelsStopsThem) {
  rows("TestMode On");
  rows("SetMotor LWheelDist 900 RWheelDist 900 Speed 100");
  run_for(1);
  EXPECT_TRUE(rows("SetMotor LWheelDist 0 RWheelDist 0 Speed 0").empty());
  run_for(1);
  EXPECT_TRUE(body_.moving()) << "the last move goes on";
  double x = body_.pose().x;
  rows("SetMotor LWheelDisable RWheelDisable");
  run_for(1);
  EXPECT_FALSE(body_.moving());
  EXPECT_DOUBLE_EQ(body_.pose().x, x);
}

TEST_F(Botvac, DrivingIntoAWallEndsTheMoveWithTheFrontBumperPressed) {
  rows("TestMode On");
  rows("SetMotor LWheelDist 3000 RWheelDist 3000 Speed 300");  // the wall block is at x = 7
  run_for(12);
  EXPECT_FALSE(body_.moving());
  EXPECT_LE(body_.pose().x + config_.radius_mm, 7 * kCellMm + 0.5);
  EXPECT_GT(body_.pose().x + config_.radius_mm, 7 * kCellMm - 10);
  auto sensors = rows("GetDigitalSensors");
  EXPECT_NE(std::find(sensors.begin(), sensors.end(), "LFRONTBIT,1"), sensors.end());
  EXPECT_NE(std::find(sensors.begin(), sensors.end(), "RFRONTBIT,1"), sensors.end());
  // Backing away releases it.
  rows("SetMotor LWheelDist -200 RWheelDist -200 Speed 200");
  run_for(2);
  EXPECT_FALSE(body_.bumpers().any());
}

TEST_F(Botvac, ALiftedRobotStopsAndSaysSo) {
  rows("TestMode On");
  rows("SetMotor LWheelDist 900 RWheelDist 900 Speed 100");
  body_.set_lifted(true);
  run_for(1);
  EXPECT_FALSE(body_.moving());
  auto sensors = rows("GetDigitalSensors");
  EXPECT_NE(std::find(sensors.begin(), sensors.end(), "SNSR_LEFT_WHEEL_EXTENDED,1"), sensors.end());
  auto errors = rows("GetErr");
  EXPECT_NE(std::find(errors.begin(), errors.end(), "257 - (UI_ERROR_PICKED_UP)"), errors.end());
}

TEST_F(Botvac, ADropTheMapDoesNotShowIsSeenByTheDropSensorsBeforeAWheelFallsIn) {
  body_.set_drop(Cell{4, 2}, 80.0);  // three cells ahead of the base, x from 1320 mm
  auto has = [&](const std::string& row) {
    auto r = rows("GetAnalogSensors");
    return std::find(r.begin(), r.end(), row) != r.end();
  };
  EXPECT_TRUE(has("DropSensorLeft,mm,12,"));
  EXPECT_TRUE(has("DropSensorRight,mm,12,"));
  rows("TestMode On");
  // The sensors, 110 mm ahead of the axle, reach the drop after 715 mm; the wheels after 825.
  rows("SetMotor LWheelDist 760 RWheelDist 760 Speed 200");
  run_for(5);
  EXPECT_TRUE(has("DropSensorLeft,mm,92,"));
  EXPECT_TRUE(has("DropSensorRight,mm,92,"));
  EXPECT_FALSE(body_.fallen());
  EXPECT_FALSE(body_.bumpers().any()) << "a drop stops no bumper";
  EXPECT_NEAR(body_.ray(0.0), 7 * kCellMm - (body_.pose().x - config_.lds_offset_mm), 1.0)
      << "the laser sees over it to the wall block";
  rows("SetMotor LWheelDist 300 RWheelDist 300 Speed 200");
  run_for(3);
  EXPECT_TRUE(body_.fallen());
  EXPECT_FALSE(body_.moving());
  EXPECT_LT(body_.pose().x, 4 * kCellMm + 10) << "stopped at the edge";
  auto sensors = rows("GetDigitalSensors");
  EXPECT_NE(std::find(sensors.begin(), sensors.end(), "SNSR_LEFT_WHEEL_EXTENDED,1"), sensors.end());
  body_.set_lifted(false);
  EXPECT_TRUE(body_.lifted()) << "stuck until lifted out";
  body_.place(body_.home());
  body_.set_lifted(false);
  EXPECT_FALSE(body_.lifted());
}

TEST_F(Botvac, TheScanMeasuresTheMapWithNoiseDropoutsAndFlags) {
  rows("TestMode On");
  auto still = rows("GetLDSScan");
  EXPECT_EQ(still.back(), "ROTATION_SPEED,0.00") << "not turning: zeros";
  EXPECT_EQ(still[1], "0,0,0,0");
  rows("SetLDSRotation On");
  int valid = 0, flagged = 0, close = 0;
  for (int scan = 0; scan < 20; ++scan) {
    auto readings = body_.scan();
    for (int a = 0; a < 360; ++a) {
      const LaserReading& r = readings[size_t(a)];
      if (r.error != 0) {
        ++flagged;
        continue;
      }
      if (r.distance_mm >= 16384) continue;
      ++valid;
      double truth = body_.ray(body_.pose().theta + a * kPi / 180.0);
      close += std::abs(r.distance_mm - truth) < 3 * (10 + 0.01 * truth) ? 1 : 0;
    }
  }
  EXPECT_GT(valid, 20 * 360 * 95 / 100);
  EXPECT_GT(flagged, 20 * 360 / 100) << "about 2 % flagged";
  EXPECT_GT(close, valid * 99 / 100) << "within three sigmas of the true range";
  // Straight ahead from the base: the wall block at x = 7 cells, from the scanner behind the axle.
  EXPECT_NEAR(body_.ray(0.0), 7 * kCellMm - (1.5 * kCellMm - config_.lds_offset_mm), 1e-6);
  auto scan = rows("GetLDSScan");
  ASSERT_EQ(scan.size(), 362u);
  EXPECT_EQ(scan.front(), "AngleInDegrees,DistInMM,Intensity,ErrorCodeHEX");
  EXPECT_EQ(scan.back(), "ROTATION_SPEED,5.02");
}

TEST_F(Botvac, TheConsoleRefusesWhatTheFirmwareRefuses) {
  EXPECT_EQ(say("Get"),
            "Get\r\nAmbiguous command: GetVersion GetCharger GetErr GetState "
            "GetDigitalSensors GetAnalogSensors GetMotors GetLDSScan\r\n\x1a");
  EXPECT_EQ(say("Fly"), "Unknown Cmd: 'Fly'\r\n\x1a");
  EXPECT_EQ(rows(" GetCharger").size(), 1u) << "a leading space";
  EXPECT_EQ(rows("getch").size(), 16u) << "GetCharger by prefix";
  rows("TestMode On");
  EXPECT_EQ(rows("SetMotor Brush RPM 1400 LWheelDist 10 RWheelDist 10 Speed 10").size(), 1u);
  EXPECT_EQ(rows("SetMotor VacuumSpeed 80").size(), 1u);
  EXPECT_EQ(rows("SetMotor LWheelD 10").size(), 1u) << "ambiguous: LWheelDist or LWheelDisable";
  EXPECT_EQ(rows("SetMotor LWheelDist 10000 RWheelDist 0 Speed 100").size(), 1u);
  EXPECT_EQ(rows("SetMotor LWheelDist -9223372036854775808 RWheelDist 0 Speed 100").size(), 1u);
  EXPECT_EQ(rows("SetMotor LWheelDist 100 RWheelDist 100").size(), 1u) << "no Speed";
  EXPECT_FALSE(body_.moving());
  EXPECT_EQ(rows("Clean House").size(), 1u) << "not in TestMode";
  EXPECT_TRUE(rows("SetMotor VacuumOn VacuumSpeed 70").empty());
  EXPECT_EQ(body_.vacuum_percent(), 70);
  rows("TestMode Off");
  EXPECT_EQ(body_.vacuum_percent(), 0) << "TestMode Off stops what it started";
  EXPECT_TRUE(rows("PlaySound SoundID 20").empty());
  EXPECT_EQ(console_.last_sound(), 20);
}

TEST_F(Botvac, TheFirmwaresHouseCleanLeavesTheBaseAndComesBack) {
  EXPECT_TRUE(rows("Clean House").empty());
  EXPECT_EQ(console_.ui_state(), "UIMGR_STATE_HOUSECLEANINGRUNNING");
  EXPECT_FALSE(body_.on_base());
  rows("Clean Stop");
  EXPECT_EQ(console_.ui_state(), "UIMGR_STATE_HOUSECLEANINGPAUSED");
  run_for(120);
  EXPECT_FALSE(body_.on_base()) << "paused: the clean's time stands still";
  rows("Clean");
  EXPECT_EQ(console_.ui_state(), "UIMGR_STATE_HOUSECLEANINGRUNNING");
  double before = body_.charge();
  run_for(61);
  EXPECT_EQ(console_.ui_state(), "UIMGR_STATE_IDLE");
  EXPECT_TRUE(body_.on_base());
  EXPECT_LT(before - body_.charge(), 2.0);
  rows("Clean Spot");
  rows("Clean Stop");
  rows("Clean Stop");
  EXPECT_EQ(console_.ui_state(), "UIMGR_STATE_IDLE") << "the second Stop stops";
}

TEST_F(Botvac, SlipMakesTheOdometryDriftFromTheTruePath) {
  config_.slip = 0.02;
  BotvacBody slippery(map_.grid, map_.grid.bases()[0], config_);
  slippery.move(1000, 1000, 200);
  for (int i = 0; i < 60; ++i)
    slippery.advance(Duration(100));
  double travelled = slippery.pose().x - 1.5 * kCellMm;
  EXPECT_NEAR(travelled, 1000, 1.0);
  EXPECT_NE(slippery.left_position_mm(), slippery.right_position_mm());
  EXPECT_NEAR(double(slippery.left_position_mm()), 1000, 60);
}

}  // namespace
}  // namespace roboclean::sim
