#include "simulator_backend/botvac/botvac_console.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <span>

namespace roboclean::sim {
namespace {

constexpr std::string_view kCommands[] = {"Help",
                                          "GetVersion",
                                          "GetCharger",
                                          "GetErr",
                                          "GetState",
                                          "GetDigitalSensors",
                                          "GetAnalogSensors",
                                          "GetMotors",
                                          "GetLDSScan",
                                          "TestMode",
                                          "SetLDSRotation",
                                          "SetMotor",
                                          "PlaySound",
                                          "Clean",
                                          "SetEvent"};

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

// The name @p token stands for among @p names: an exact match, else the only one it begins;
// nullopt with @p ambiguous set when several begin with it.
std::optional<std::string_view> match(std::string_view token,
                                      std::span<const std::string_view> names,
                                      std::string* ambiguous = nullptr) {
  std::vector<std::string_view> hits;
  for (std::string_view n : names) {
    if (iequals(n, token)) return n;
    if (n.size() > token.size() && iequals(n.substr(0, token.size()), token)) hits.push_back(n);
  }
  if (hits.size() == 1) return hits.front();
  if (hits.size() > 1 && ambiguous != nullptr) {
    for (std::string_view h : hits)
      *ambiguous += (ambiguous->empty() ? "" : " ") + std::string(h);
  }
  return std::nullopt;
}

std::optional<int64_t> integer(std::string_view s) {
  int64_t v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::vector<std::string> words(std::string_view line) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < line.size()) {
    size_t j = line.find(' ', i);
    if (j == std::string_view::npos) j = line.size();
    if (j > i) out.emplace_back(line.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

std::string frame(std::string_view echo, const std::vector<std::string>& rows) {
  std::string out = std::string(echo) + "\r\n";
  for (const std::string& r : rows)
    out += r + "\r\n";
  return out + '\x1a';
}

}  // namespace

BotvacConsole::BotvacConsole(BotvacBody& body, BotvacIdentity identity, CleanTimes times)
    : body_(body), identity_(std::move(identity)), times_(times) {}

std::string BotvacConsole::answer(std::string_view line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' '))
    line.remove_suffix(1);
  if (!line.empty() && line.front() == ' ') {
    return frame(line, {"A command never starts with a space."});
  }
  auto tokens = words(line);
  if (tokens.empty()) return frame("", {});
  std::string ambiguous;
  auto verb = match(tokens.front(), kCommands, &ambiguous);
  if (!verb && !ambiguous.empty()) return frame(line, {"Ambiguous command: " + ambiguous});
  if (!verb || (*verb == "SetEvent" && !identity_.set_event))
    return fmt::format("Unknown Cmd: '{}'\r\n\x1a", tokens.front());
  tokens.erase(tokens.begin());
  return frame(line, run(std::string(*verb), tokens));
}

std::vector<std::string> BotvacConsole::run(const std::string& verb,
                                            const std::vector<std::string>& args) {
  if (verb == "Help") return {std::begin(kCommands), std::end(kCommands)};
  if (verb == "GetVersion") {
    return {"Component,Major,Minor,Build,Aux", "Model," + identity_.model + ",905-0415,",
            "Serial Number,OPS," + identity_.serial_mac + ",P", "Software," + identity_.software,
            "LDS Software,V2.6.15295,0000000001,"};
  }
  if (verb == "GetCharger") return charger();
  if (verb == "GetErr") return errors();
  if (verb == "GetState") {
    return {"Current UI State is: " + ui_state(),
            std::string("Current Robot State is: ") +
                (clean_ != FirmwareClean::None && !paused_ ? "ST_C_Cleaning" : "ST_C_Idle")};
  }
  if (verb == "GetDigitalSensors") return digital_sensors();
  if (verb == "GetAnalogSensors") return analog_sensors();
  if (verb == "GetMotors") return motors();
  if (verb == "GetLDSScan") return lds_scan();
  if (verb == "SetMotor") return set_motor(args);
  if (verb == "Clean") return clean(args);
  if (verb == "SetEvent") return set_event(args);
  static constexpr std::string_view kOnOff[] = {"On", "Off"};
  auto on_off = args.empty() ? std::nullopt : match(args[0], kOnOff);
  if (verb == "TestMode") {
    if (args.empty()) return {std::string("TestMode: ") + (test_mode_ ? "On" : "Off")};
    if (!on_off) return {"TestMode: On or Off"};
    if (*on_off == "On" && clean_ != FirmwareClean::None) {
      clean_ = FirmwareClean::None;  // the firmware's clean is abandoned where it is
    }
    if (*on_off == "On") dock_failed_ = false;
    test_mode_ = *on_off == "On";
    if (!test_mode_) {
      // Handing back to the firmware stops everything TestMode started.
      body_.set_wheels_enabled(false);
      body_.set_wheels_enabled(true);
      body_.set_brush_rpm(0);
      body_.set_vacuum_percent(0);
      body_.set_lds_rotating(false);
    }
    return {};
  }
  if (verb == "SetLDSRotation") {
    if (!test_mode_) return {"SetLDSRotation needs TestMode On"};
    if (!on_off) return {"SetLDSRotation: On or Off"};
    body_.set_lds_rotating(*on_off == "On");
    return {};
  }
  // PlaySound
  if (args.size() == 1 && iequals(args[0], "Stop")) return {};
  static constexpr std::string_view kSound[] = {"SoundID"};
  auto id = args.size() == 2 && match(args[0], kSound) ? integer(args[1]) : std::nullopt;
  if (!id || *id < 0 || *id > 21) return {"PlaySound SoundID 0-21, or PlaySound Stop"};
  last_sound_ = int32_t(*id);
  return {};
}

std::vector<std::string> BotvacConsole::set_motor(const std::vector<std::string>& args) {
  static constexpr std::string_view kNames[] = {"LWheelDist",
                                                "RWheelDist",
                                                "Speed",
                                                "Accel",
                                                "RPM",
                                                "VacuumSpeed",
                                                "SideBrushPower",
                                                "LWheelDisable",
                                                "RWheelDisable",
                                                "LWheelEnable",
                                                "RWheelEnable",
                                                "Brush",
                                                "BrushEnable",
                                                "BrushDisable",
                                                "VacuumOn",
                                                "VacuumOff",
                                                "SideBrushEnable",
                                                "SideBrushDisable",
                                                "SideBrushOn",
                                                "SideBrushOff"};
  constexpr size_t kValued = 7;  // the first seven take a value
  if (!test_mode_) return {"SetMotor needs TestMode On"};
  std::map<std::string_view, int64_t> values;
  std::vector<std::string_view> flags;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string ambiguous;
    auto name = match(args[i], kNames, &ambiguous);
    if (!name) {
      return {ambiguous.empty() ? "SetMotor: unknown parameter " + args[i]
                                : "SetMotor: " + args[i] + " could be " + ambiguous};
    }
    if (size_t(std::find(std::begin(kNames), std::end(kNames), *name) - std::begin(kNames)) >=
        kValued) {
      flags.push_back(*name);
      continue;
    }
    auto v = i + 1 < args.size() ? integer(args[i + 1]) : std::nullopt;
    if (!v) return {"SetMotor: " + std::string(*name) + " needs a number"};
    values[*name] = *v;
    ++i;
  }
  auto has = [&](std::string_view f) {
    return std::find(flags.begin(), flags.end(), f) != flags.end();
  };
  bool wheels = values.count("LWheelDist") || values.count("RWheelDist");
  if (has("Brush") && (wheels || has("VacuumOn"))) {
    return {"SetMotor: Brush cannot share a line with the wheels or the vacuum"};
  }
  if (values.count("VacuumSpeed") && !has("VacuumOn"))
    return {"SetMotor: VacuumSpeed needs VacuumOn"};
  if (wheels) {
    int64_t l = values["LWheelDist"], r = values["RWheelDist"];
    if (!values.count("Speed")) return {"SetMotor: a wheel move needs Speed"};
    int64_t speed = values["Speed"];
    if (l <= -10000 || l >= 10000 || r <= -10000 || r >= 10000 || speed < 0 || speed > 350) {
      return {"SetMotor: wheel distances within +-9999 mm, Speed 0-350 mm/s"};
    }
    body_.move(double(l), double(r), double(speed));
  }
  if (has("LWheelDisable") || has("RWheelDisable")) body_.set_wheels_enabled(false);
  if (has("LWheelEnable") || has("RWheelEnable")) body_.set_wheels_enabled(true);
  if (has("Brush")) {
    int64_t rpm = values.count("RPM") ? values["RPM"] : 1400;
    if (rpm < 0 || rpm > 10000) return {"SetMotor: RPM 0-10000"};
    body_.set_brush_rpm(int32_t(rpm));
  }
  if (has("BrushDisable")) body_.set_brush_rpm(0);
  if (has("VacuumOn")) {
    int64_t speed = values.count("VacuumSpeed") ? values["VacuumSpeed"] : 80;
    if (speed < 1 || speed > 100) return {"SetMotor: VacuumSpeed 1-100"};
    body_.set_vacuum_percent(int32_t(speed));
  }
  if (has("VacuumOff")) body_.set_vacuum_percent(0);
  return {};
}

std::vector<std::string> BotvacConsole::clean(const std::vector<std::string>& args) {
  static constexpr std::string_view kKinds[] = {"House", "Spot",   "Stop",
                                                "Width", "Height", "Persistent"};
  if (test_mode_) return {"Clean: not in TestMode (send TestMode Off first)"};
  std::optional<std::string_view> kind;
  for (const std::string& a : args) {
    auto m = match(a, kKinds);
    if (m == "House" || m == "Spot" || m == "Stop") kind = m;
  }
  if (kind == "Stop") {
    if (clean_ == FirmwareClean::None) return {};
    if (!paused_) {
      paused_ = true;  // the first Stop pauses, the second stops
    } else {
      clean_ = FirmwareClean::None;
      paused_ = false;
      body_.set_brush_rpm(0);
      body_.set_vacuum_percent(0);
    }
    return {};
  }
  if (!kind && clean_ != FirmwareClean::None && paused_) {
    paused_ = false;  // bare Clean resumes
    return {};
  }
  clean_ = kind == "Spot" ? FirmwareClean::Spot : FirmwareClean::House;
  paused_ = false;
  clean_left_ = clean_ == FirmwareClean::Spot ? times_.spot : times_.house;
  clean_from_ = body_.pose();
  if (clean_ == FirmwareClean::House && body_.on_base()) {
    // Off the base for the run: one cell ahead of it.
    Pose out = clean_from_;
    out.x += kCellMm * std::cos(out.theta);
    out.y += kCellMm * std::sin(out.theta);
    body_.place(out);
  }
  body_.set_brush_rpm(1400);
  body_.set_vacuum_percent(80);
  return {};
}

// SetEvent event UIMGR_EVENT_SMARTAPP_SEND_TO_BASE SKey KEY: the firmware finds its base
// when it is near enough to see it, and drives onto it rear first.
std::vector<std::string> BotvacConsole::set_event(const std::vector<std::string>& args) {
  std::map<std::string, std::string> values;
  for (size_t i = 0; i + 1 < args.size(); i += 2)
    values[args[i]] = args[i + 1];
  if (args.size() % 2 != 0 || !values.count("event") || !values.count("SKey"))
    return {"SetEvent event <EVENT> SKey <key>"};
  if (values["SKey"] != identity_.skey) return {"SetEvent: invalid SKey"};
  if (values["event"] != "UIMGR_EVENT_SMARTAPP_SEND_TO_BASE")
    return {"SetEvent: " + values["event"] + " is not emulated"};
  if (test_mode_) return {"SetEvent: not in TestMode (send TestMode Off first)"};
  const double away = std::hypot(body_.pose().x - base_pose().x, body_.pose().y - base_pose().y);
  dock_failed_ = false;
  clean_ = FirmwareClean::Dock;
  paused_ = false;
  // 200 mm/s and a turn; beyond its reach it searches a while and gives up.
  clean_left_ =
      away <= times_.dock_reach_mm ? Duration(int64_t(away * 5.0) + 2000) : times_.dock_search;
  return {};
}

Pose BotvacConsole::base_pose() const {
  return body_.home();
}

void BotvacConsole::end_clean() {
  if (clean_ == FirmwareClean::Dock) {
    const double away = std::hypot(body_.pose().x - base_pose().x, body_.pose().y - base_pose().y);
    if (away <= times_.dock_reach_mm) {
      body_.place(base_pose());
    } else {
      dock_failed_ = true;
    }
  }
  if (clean_ == FirmwareClean::House) body_.place(clean_from_);  // home again, on its base
  clean_ = FirmwareClean::None;
  body_.set_brush_rpm(0);
  body_.set_vacuum_percent(0);
}

void BotvacConsole::advance(Duration dt) {
  body_.advance(dt);
  if (clean_ == FirmwareClean::None || paused_) return;
  clean_left_ -= dt;
  if (clean_left_ <= Duration(0)) end_clean();
}

std::string BotvacConsole::ui_state() const {
  if (test_mode_) return "UIMGR_STATE_TESTMODE";
  if (clean_ == FirmwareClean::House) {
    return paused_ ? "UIMGR_STATE_HOUSECLEANINGPAUSED" : "UIMGR_STATE_HOUSECLEANINGRUNNING";
  }
  if (clean_ == FirmwareClean::Spot) {
    return paused_ ? "UIMGR_STATE_SPOTCLEANINGPAUSED" : "UIMGR_STATE_SPOTCLEANINGRUNNING";
  }
  if (clean_ == FirmwareClean::Dock) return "UIMGR_STATE_DOCKINGRUNNING";
  return "UIMGR_STATE_IDLE";
}

std::vector<std::string> BotvacConsole::charger() const {
  int fuel = int(std::floor(body_.charge()));
  bool base = body_.on_base();
  return {"Label,Value",
          fmt::format("FuelPercent,{}", fuel),
          "BatteryOverTemp,0",
          fmt::format("ChargingActive,{}", body_.charging() ? 1 : 0),
          "ChargingEnabled,1",
          "ConfidentOnFuel,1",
          fmt::format("OnReservedFuel,{}", fuel < 10 ? 1 : 0),
          fmt::format("EmptyFuel,{}", fuel == 0 ? 1 : 0),
          "BatteryFailure,0",
          fmt::format("ExtPwrPresent,{}", base ? 1 : 0),
          "ThermistorPresent,1",
          "BattTempCAvg,27",
          fmt::format("VBattV,{:.2f}", 13.2 + 3.4 * body_.charge() / 100.0),
          fmt::format("VExtV,{:.2f}", base ? 22.8 : 0.0),
          "Charger_mAH,0",
          "Discharge_mAH,0"};
}

// The codes follow the firmware's scheme (200 none, alerts below 243, errors above); the
// numbers of these two are the emulator's own.
std::vector<std::string> BotvacConsole::errors() const {
  return {"Error",
          body_.lifted() ? "257 - (UI_ERROR_PICKED_UP)"
          : dock_failed_ ? "243 - (UI_ERROR_UNABLE_TO_RETURN_TO_BASE)"
                         : "200 - (UI_ERROR_NONE)",
          "Alert",
          body_.charge() < 15.0 ? "230 - (UI_ALERT_LOW_BATTERY)" : "200 - (UI_ALERT_NONE)",
          "USB state",
          "Connected"};
}

std::vector<std::string> BotvacConsole::motors() const {
  auto rpm = [&](bool on) { return on && body_.moving() ? 60 : 0; };
  return {"Parameter,Value",
          fmt::format("Brush_RPM,{}", body_.brush_rpm()),
          fmt::format("Brush_mA,{}", body_.brush_rpm() > 0 ? 180 : 0),
          fmt::format("Vacuum_RPM,{}", body_.vacuum_percent() * 120),
          fmt::format("Vacuum_mA,{}", body_.vacuum_percent() > 0 ? 900 : 0),
          fmt::format("LeftWheel_RPM,{}", rpm(true)),
          "LeftWheel_Load%,0",
          fmt::format("LeftWheel_PositionInMM,{}", body_.left_position_mm()),
          "LeftWheel_Speed,0",
          fmt::format("RightWheel_RPM,{}", rpm(true)),
          "RightWheel_Load%,0",
          fmt::format("RightWheel_PositionInMM,{}", body_.right_position_mm()),
          "RightWheel_Speed,0",
          "ROTATION_SPEED,0.00",
          "SideBrush_mA,0"};
}

std::vector<std::string> BotvacConsole::digital_sensors() const {
  auto b = body_.bumpers();
  auto bit = [](bool v) { return v ? 1 : 0; };
  return {"Digital Sensor Name, Value",
          fmt::format("SNSR_DC_JACK_IS_IN,{}", bit(body_.on_base())),
          "SNSR_DUSTBIN_IS_IN,1",
          fmt::format("SNSR_LEFT_WHEEL_EXTENDED,{}", bit(body_.lifted())),
          fmt::format("SNSR_RIGHT_WHEEL_EXTENDED,{}", bit(body_.lifted())),
          fmt::format("LSIDEBIT,{}", bit(b.left_side)),
          fmt::format("LFRONTBIT,{}", bit(b.left_front)),
          fmt::format("RSIDEBIT,{}", bit(b.right_side)),
          fmt::format("RFRONTBIT,{}", bit(b.right_front)),
          "LLDSBIT,0",
          "RLDSBIT,0"};
}

// The D series' rows (name, unit, value, and a trailing comma); the emulator's battery, wall and
// accelerometer values are plausible constants, its drop sensors are the body's.
std::vector<std::string> BotvacConsole::analog_sensors() const {
  const auto drops = body_.drop_readings();
  return {"SensorName,Unit,Value",
          fmt::format("BatteryVoltage,mV,{},", std::lround(13200 + 34 * body_.charge())),
          fmt::format("BatteryCurrent,mA,{},", body_.charging() ? 1200 : -420),
          "BatteryTemperature,mC,27500,",
          fmt::format("ExternalVoltage,mV,{},", body_.on_base() ? 22800 : 0),
          "AccelerometerX,mG,4,",
          "AccelerometerY,mG,-9,",
          "AccelerometerZ,mG,1002,",
          fmt::format("VacuumCurrent,mA,{},", body_.vacuum_percent() > 0 ? 900 : 0),
          "SideBrushCurrent,mA,0,",
          "MagSensorLeft,VAL,0,",
          "MagSensorRight,VAL,0,",
          "WallSensor,mm,60,",
          fmt::format("DropSensorLeft,mm,{},", drops.left_mm),
          fmt::format("DropSensorRight,mm,{},", drops.right_mm)};
}

std::vector<std::string> BotvacConsole::lds_scan() {
  std::vector<std::string> rows = {"AngleInDegrees,DistInMM,Intensity,ErrorCodeHEX"};
  auto readings = body_.scan();
  for (size_t a = 0; a < readings.size(); ++a) {
    const LaserReading& r = readings[a];
    rows.push_back(fmt::format("{},{},{},{:X}", a, r.distance_mm, r.intensity, r.error));
  }
  rows.push_back(body_.lds_rotating() ? "ROTATION_SPEED,5.02" : "ROTATION_SPEED,0.00");
  return rows;
}

}  // namespace roboclean::sim
