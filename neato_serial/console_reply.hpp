// The Botvac console's replies: the frame (echo, CRLF lines, the 0x1A end) and the parsers of
// the replies we read. Rows and columns differ between firmwares, so every value is found by its
// label, and a missing or malformed value is an error that names the command, the label and
// the line.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.hpp"

namespace roboclean::neato_serial {

inline constexpr char kReplyEnd = '\x1a';

// One reply: the echoed command and the lines after it, without line ends.
struct ConsoleReply {
  std::string command;  // as sent
  std::string echo;
  std::vector<std::string> lines;
};

// Splits a complete reply (everything up to and including the 0x1A) to @p command.
Result<ConsoleReply> split_reply(std::string_view bytes, std::string_view command);

// Whether @p echo is the console's echo of @p command (the whole line, or only its verb;
// case-insensitive, as the console matches commands).
bool echoes(std::string_view echo, std::string_view command);

// The reply's rows as label and the fields after it; the first row is the header.
class LabelTable {
 public:
  // @p value_column: the field after the label that holds the value (GetAnalogSensors has a unit
  // between them).
  explicit LabelTable(const ConsoleReply& reply, size_t value_column = 0);
  std::optional<std::string_view> text(std::string_view label) const;
  Result<double> number(std::string_view label) const;
  Result<int64_t> integer(std::string_view label) const;
  Result<bool> flag(std::string_view label) const;  // 0 or 1
  // "CMD: reply line N: " for the row of @p label (just "CMD: " when there is none).
  std::string place(std::string_view label) const;

 private:
  struct Row {
    std::string label;
    std::vector<std::string> fields;
    size_t line = 0;  // 1-based, counting the echo as line 1
  };
  const Row* find(std::string_view label) const;
  Result<std::string_view> value(std::string_view label) const;

  std::string command_;
  size_t value_column_;
  std::vector<Row> rows_;
};

struct VersionInfo {
  std::string model;       // "BotVacD7Connected"
  std::string serial_mac;  // the 12 hex digits of the Serial Number row (empty when absent)
  std::string software;    // "4.5.3.189"
};
Result<VersionInfo> parse_version(const ConsoleReply& reply);

struct ChargerState {
  int32_t fuel_percent = 0;
  bool charging = false;
  bool external_power = false;  // on the base (or a charger plugged in)
  bool battery_failure = false;
  double battery_volts = 0.0;
};
Result<ChargerState> parse_charger(const ConsoleReply& reply);

// GetErr: the D series prints an error and an alert block, the XV one "NNN - text" line.
// 200 means none.
struct ConsoleFault {
  int32_t code = 0;
  std::string name;  // "UI_ERROR_DUST_BIN_MISSING", or the XV text
};
struct ErrorState {
  std::optional<ConsoleFault> error;
  std::optional<ConsoleFault> alert;
};
Result<ErrorState> parse_errors(const ConsoleReply& reply);

struct LdsReading {
  int32_t distance_mm = 0;
  int32_t intensity = 0;
  uint16_t error = 0;  // hex on the wire; nonzero is a flagged reading
  // Distances with the strength-warning bit (16384 and more) and zeros are not ranges.
  bool valid() const { return error == 0 && distance_mm > 0 && distance_mm < 16384; }
};
// 360 readings by angle in degrees (0 = forward, counter-clockwise positive).
struct LdsScan {
  std::array<LdsReading, 360> readings{};
  double rotation_hz = 0.0;
  int32_t valid_count() const;
};
Result<LdsScan> parse_lds_scan(const ConsoleReply& reply);

struct MotorState {
  int64_t left_mm = 0;  // cumulative wheel positions: use differences
  int64_t right_mm = 0;
  int32_t left_load_percent = 0;
  int32_t right_load_percent = 0;
};
Result<MotorState> parse_motors(const ConsoleReply& reply);

struct DigitalSensors {
  bool on_dock_power = false;  // SNSR_DC_JACK_IS_IN
  bool bin_in = false;
  bool left_wheel_dropped = false;
  bool right_wheel_dropped = false;
  bool bumped = false;  // any bumper, LDS turret included
};
Result<DigitalSensors> parse_digital_sensors(const ConsoleReply& reply);

// GetAnalogSensors: the drop (cliff) sensors, distance from the sensor down to the floor. The D
// series prints `DropSensorLeft,mm,<v>,`, the XV `LeftDropInMM,<v>`.
struct AnalogSensors {
  int32_t drop_left_mm = 0;
  int32_t drop_right_mm = 0;
};
Result<AnalogSensors> parse_analog_sensors(const ConsoleReply& reply);

}  // namespace roboclean::neato_serial
