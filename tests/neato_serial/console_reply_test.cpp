// The console's replies, as D-series and XV firmwares print them: values by label, whatever the
// row order; every malformed reply an error that names the command and the line.
#include "neato_serial/console_reply.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace roboclean::neato_serial {
namespace {

std::string frame(const std::string& echo, const std::vector<std::string>& rows) {
  std::string out = echo + "\r\n";
  for (const std::string& r : rows)
    out += r + "\r\n";
  return out + kReplyEnd;
}

ConsoleReply reply(const std::string& command, const std::vector<std::string>& rows) {
  auto r = split_reply(frame(command, rows), command);
  EXPECT_TRUE(r) << r.error().message;
  return r.value_or(ConsoleReply{});
}

std::string scan_rows(std::vector<std::string>& rows, int count = 360) {
  rows = {"AngleInDegrees,DistInMM,Intensity,ErrorCodeHEX"};
  for (int a = 0; a < count; ++a) {
    if (a == 10)
      rows.push_back("10,0,0,8035");  // flagged
    else if (a == 20)
      rows.push_back("20,16560,9,0");  // strength-warning bit
    else if (a == 30)
      rows.push_back("30,0,0,0");  // no return
    else
      rows.push_back(std::to_string(a) + "," + std::to_string(1000 + a) + ",700,0");
  }
  rows.push_back("ROTATION_SPEED,5.02");
  return "GetLDSScan";
}

TEST(ConsoleReply, AFrameIsTheEchoThenItsLinesUpToTheEndMark) {
  auto r = split_reply("GetCharger\r\nLabel,Value\r\n\r\nFuelPercent,71\r\n\x1a", "GetCharger");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->echo, "GetCharger");
  EXPECT_EQ(r->lines, (std::vector<std::string>{"Label,Value", "FuelPercent,71"}));
  EXPECT_TRUE(split_reply("Clean\r\n\x1a", "Clean House")) << "the echo may be the verb alone";
  EXPECT_TRUE(split_reply("getcharger\n\x1a", "GetCharger")) << "LF alone, any case";
}

TEST(ConsoleReply, AFrameThatIsNotTheCommandsIsRefusedWithWhy) {
  auto other = split_reply("GetErr\r\n\x1a", "GetCharger");
  ASSERT_FALSE(other);
  EXPECT_EQ(other.error().code, Errc::Protocol);
  EXPECT_NE(other.error().message.find("echoes 'GetErr'"), std::string::npos);
  auto unknown = split_reply("Unknown Cmd: 'GetRobotPos'\r\n\x1a", "GetRobotPos Raw");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, Errc::Rejected);
  EXPECT_FALSE(split_reply("GetCharger\r\nFuelPercent,71\r\n", "GetCharger")) << "no end mark";
  auto binary = split_reply("GetCharger\r\nFuel\x01Percent\r\n\x1a", "GetCharger");
  ASSERT_FALSE(binary);
  EXPECT_NE(binary.error().message.find("line 2"), std::string::npos) << binary.error().message;
  EXPECT_FALSE(split_reply("\r\n\x1a", "GetCharger")) << "empty";
}

TEST(ConsoleReply, VersionGivesTheModelTheSerialsMacAndTheSoftware) {
  auto v = parse_version(
      reply("GetVersion", {"Component,Major,Minor,Build,Aux", "Model,BotVacD7Connected,905-0415,",
                           "Serial Number,OPS,40bd32a1b2c3,P", "Software,4,5,3,189,0"}));
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->model, "BotVacD7Connected");
  EXPECT_EQ(v->serial_mac, "40bd32a1b2c3");
  EXPECT_EQ(v->software, "4.5.3.189");
  EXPECT_FALSE(parse_version(reply("GetVersion", {"Model,XV11"}))) << "no Software row";
}

TEST(ConsoleReply, ChargerReadsByLabelInAnyOrder) {
  auto c = parse_charger(reply("GetCharger", {"Label,Value", "VBattV,15.62", "ExtPwrPresent,1",
                                              "ChargingActive,1", "FuelPercent,71"}));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->fuel_percent, 71);
  EXPECT_TRUE(c->charging);
  EXPECT_TRUE(c->external_power);
  EXPECT_DOUBLE_EQ(c->battery_volts, 15.62);
  auto bad = parse_charger(reply(
      "GetCharger", {"Label,Value", "FuelPercent,seventy", "ChargingActive,0", "ExtPwrPresent,0"}));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("reply line 3: FuelPercent is 'seventy'"), std::string::npos)
      << bad.error().message;
  EXPECT_FALSE(parse_charger(
      reply("GetCharger", {"FuelPercent,171", "ChargingActive,0", "ExtPwrPresent,0"})));
  EXPECT_FALSE(parse_charger(
      reply("GetCharger", {"FuelPercent,50", "ChargingActive,2", "ExtPwrPresent,0"})));
}

TEST(ConsoleReply, ErrorsReadTheDSeriesBlocksAndTheXvLine) {
  auto d = parse_errors(
      reply("GetErr", {"Error", "243 - (UI_ERROR_DUST_BIN_MISSING)", "Alert",
                       "229 - (UI_ALERT_BRUSH_CHANGE)", "USB state", "1 - connected"}));
  ASSERT_TRUE(d) << d.error().message;
  ASSERT_TRUE(d->error && d->alert);
  EXPECT_EQ(d->error->code, 243);
  EXPECT_EQ(d->error->name, "UI_ERROR_DUST_BIN_MISSING");
  EXPECT_EQ(d->alert->name, "UI_ALERT_BRUSH_CHANGE");
  auto none = parse_errors(
      reply("GetErr", {"Error", "200 - (UI_ERROR_NONE)", "Alert", "200 - (UI_ALERT_NONE)"}));
  ASSERT_TRUE(none);
  EXPECT_FALSE(none->error || none->alert);
  auto xv = parse_errors(reply("GetErr", {"220 - Please unplug my USB cable"}));
  ASSERT_TRUE(xv && xv->alert);
  EXPECT_EQ(xv->alert->code, 220);
  EXPECT_FALSE(parse_errors(reply("GetErr", {"Error", "99 - (UI_ERROR_X)"}))) << "out of range";
}

TEST(ConsoleReply, AScanHas360ReadingsAndKnowsWhichAreRanges) {
  std::vector<std::string> rows;
  auto scan = parse_lds_scan(reply(scan_rows(rows), rows));
  ASSERT_TRUE(scan) << scan.error().message;
  EXPECT_DOUBLE_EQ(scan->rotation_hz, 5.02);
  EXPECT_EQ(scan->readings[90].distance_mm, 1090);
  EXPECT_EQ(scan->readings[10].error, 0x8035);
  EXPECT_FALSE(scan->readings[10].valid());
  EXPECT_FALSE(scan->readings[20].valid());
  EXPECT_FALSE(scan->readings[30].valid());
  EXPECT_EQ(scan->valid_count(), 357);
}

TEST(ConsoleReply, AScanMissingAReadingOrReadingOneTwiceIsRefused) {
  std::vector<std::string> rows;
  std::string command = scan_rows(rows, 359);
  auto short_scan = parse_lds_scan(reply(command, rows));
  ASSERT_FALSE(short_scan);
  EXPECT_NE(short_scan.error().message.find("359 readings"), std::string::npos);
  scan_rows(rows);
  rows[6] = "4,900,10,0";  // angle 4 again where 5 belongs
  auto twice = parse_lds_scan(reply(command, rows));
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().message.find("reply line 8: angle read twice"), std::string::npos)
      << twice.error().message;
  scan_rows(rows);
  rows.pop_back();
  EXPECT_FALSE(parse_lds_scan(reply(command, rows))) << "no ROTATION_SPEED";
  scan_rows(rows);
  rows[3] = "2,900,10,zz";
  EXPECT_FALSE(parse_lds_scan(reply(command, rows))) << "error code not hex";
}

TEST(ConsoleReply, MotorsGiveTheWheelPositionsAndLoads) {
  auto m =
      parse_motors(reply("GetMotors LeftWheel RightWheel",
                         {"Parameter,Value", "LeftWheel_Load%,7", "LeftWheel_PositionInMM,-1234",
                          "RightWheel_PositionInMM,1250", "RightWheel_Load%,250"}));
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->left_mm, -1234);
  EXPECT_EQ(m->right_mm, 1250);
  EXPECT_EQ(m->left_load_percent, 7);
  EXPECT_EQ(m->right_load_percent, 100) << "clamped";
  EXPECT_FALSE(parse_motors(reply("GetMotors", {"LeftWheel_PositionInMM,1"})));
}

TEST(ConsoleReply, DigitalSensorsTellBumpsDropsTheBinAndTheDock) {
  std::vector<std::string> rows = {"Digital Sensor Name, Value",
                                   "SNSR_DC_JACK_IS_IN,1",
                                   "SNSR_DUSTBIN_IS_IN,1",
                                   "SNSR_LEFT_WHEEL_EXTENDED,0",
                                   "SNSR_RIGHT_WHEEL_EXTENDED,1",
                                   "LSIDEBIT,0",
                                   "LFRONTBIT,0",
                                   "RSIDEBIT,0",
                                   "RFRONTBIT,0"};
  auto d = parse_digital_sensors(reply("GetDigitalSensors", rows));
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_TRUE(d->on_dock_power);
  EXPECT_TRUE(d->bin_in);
  EXPECT_TRUE(d->right_wheel_dropped);
  EXPECT_FALSE(d->bumped) << "no LDS turret rows, as on an XV: not required";
  rows.push_back("LLDSBIT,1");
  EXPECT_TRUE(parse_digital_sensors(reply("GetDigitalSensors", rows))->bumped);
  rows.erase(rows.begin() + 5);  // LSIDEBIT gone
  auto missing = parse_digital_sensors(reply("GetDigitalSensors", rows));
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no LSIDEBIT row"), std::string::npos);
}

TEST(ConsoleReply, AnalogSensorsGiveTheDropSensorsOfTheDAndTheXv) {
  std::vector<std::string> d_rows = {"SensorName,Unit,Value",  "BatteryVoltage,mV,16296,",
                                     "WallSensor,mm,70,",      "DropSensorLeft,mm,14,",
                                     "DropSensorRight,mm,95,", "MagSensorLeft,VAL,0,"};
  auto d = parse_analog_sensors(reply("GetAnalogSensors", d_rows));
  ASSERT_TRUE(d) << d.error().message;
  EXPECT_EQ(d->drop_left_mm, 14);
  EXPECT_EQ(d->drop_right_mm, 95);
  auto xv =
      parse_analog_sensors(reply("GetAnalogSensors", {"SensorName,Value", "WallSensorInMM,66",
                                                      "LeftDropInMM,21", "RightDropInMM,23"}));
  ASSERT_TRUE(xv) << xv.error().message;
  EXPECT_EQ(xv->drop_left_mm, 21);
  EXPECT_EQ(xv->drop_right_mm, 23);
  d_rows[4] = "DropSensorRight,mm,-3,";
  auto negative = parse_analog_sensors(reply("GetAnalogSensors", d_rows));
  ASSERT_FALSE(negative);
  EXPECT_NE(negative.error().message.find("DropSensorRight is -3 mm"), std::string::npos);
  EXPECT_NE(negative.error().message.find("reply line 6: DropSensorRight"), std::string::npos)
      << negative.error().message;
  d_rows[4] = "DropSensorRight,mm,,";
  auto empty = parse_analog_sensors(reply("GetAnalogSensors", d_rows));
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("reply line 6"), std::string::npos) << empty.error().message;
  d_rows.erase(d_rows.begin() + 4);
  auto missing = parse_analog_sensors(reply("GetAnalogSensors", d_rows));
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no DropSensorRight row"), std::string::npos);
}

}  // namespace
}  // namespace roboclean::neato_serial
