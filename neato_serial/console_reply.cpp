#include "neato_serial/console_reply.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>

namespace roboclean::neato_serial {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

bool istarts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

std::vector<std::string> split_fields(std::string_view line) {
  std::vector<std::string> out;
  for (;;) {
    size_t comma = line.find(',');
    out.emplace_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  // A trailing comma (GetAnalogSensors rows end with one) makes no field.
  if (out.size() > 1 && out.back().empty()) out.pop_back();
  return out;
}

template <typename T>
std::optional<T> to_number(std::string_view s, int base = 10) {
  T v{};
  const char* end = s.data() + s.size();
  std::from_chars_result r;
  if constexpr (std::is_floating_point_v<T>) {
    r = std::from_chars(s.data(), end, v);
  } else {
    r = std::from_chars(s.data(), end, v, base);
  }
  if (s.empty() || r.ec != std::errc() || r.ptr != end) return std::nullopt;
  return v;
}

Error bad(const ConsoleReply& r, size_t line, const std::string& what) {
  return Error{Errc::Protocol, fmt::format("{}: reply line {}: {}", r.command, line, what)};
}

}  // namespace

bool echoes(std::string_view echo, std::string_view command) {
  echo = trim(echo);
  command = trim(command);
  if (echo.empty()) return false;
  if (iequals(echo, command)) return true;
  size_t verb = command.find(' ');
  return verb != std::string_view::npos && iequals(echo, command.substr(0, verb));
}

Result<ConsoleReply> split_reply(std::string_view bytes, std::string_view command) {
  ConsoleReply r;
  r.command = std::string(command);
  if (bytes.empty() || bytes.back() != kReplyEnd) {
    return fail(Errc::Protocol, fmt::format("{}: reply has no end mark (0x1A)", command));
  }
  bytes.remove_suffix(1);
  size_t number = 0;
  while (!bytes.empty()) {
    size_t nl = bytes.find('\n');
    std::string_view raw = bytes.substr(0, nl);
    bytes.remove_prefix(nl == std::string_view::npos ? bytes.size() : nl + 1);
    ++number;
    for (char c : raw) {
      auto u = static_cast<unsigned char>(c);
      if ((u < 0x20 && c != '\r' && c != '\t') || u >= 0x7f) {
        return fail(Errc::Protocol, fmt::format("{}: reply line {}: byte 0x{:02x} is not text",
                                                command, number, u));
      }
    }
    std::string_view line = trim(raw);
    if (line.empty()) continue;
    if (r.echo.empty()) {
      if (istarts_with(line, "Unknown Cmd")) {
        return fail(Errc::Rejected, fmt::format("{}: the robot says {}", command, line));
      }
      if (!echoes(line, command)) {
        return fail(Errc::Protocol, fmt::format("{}: reply line {}: echoes '{}', not the command",
                                                command, number, line.substr(0, 80)));
      }
      r.echo = std::string(line);
      continue;
    }
    if (istarts_with(line, "Unknown Cmd")) {
      return fail(Errc::Rejected, fmt::format("{}: the robot says {}", command, line));
    }
    r.lines.emplace_back(line);
  }
  if (r.echo.empty()) return fail(Errc::Protocol, fmt::format("{}: empty reply", command));
  return r;
}

LabelTable::LabelTable(const ConsoleReply& reply, size_t value_column)
    : command_(reply.command), value_column_(value_column) {
  size_t line = 1;
  for (const std::string& text : reply.lines) {
    ++line;
    auto fields = split_fields(text);
    Row row;
    row.label = fields.front();
    row.fields.assign(fields.begin() + 1, fields.end());
    row.line = line;
    rows_.push_back(std::move(row));
  }
}

const LabelTable::Row* LabelTable::find(std::string_view label) const {
  for (const Row& row : rows_) {
    if (iequals(row.label, label)) return &row;
  }
  return nullptr;
}

std::optional<std::string_view> LabelTable::text(std::string_view label) const {
  const Row* row = find(label);
  if (row == nullptr || row->fields.size() <= value_column_) return std::nullopt;
  return std::string_view(row->fields[value_column_]);
}

Result<std::string_view> LabelTable::value(std::string_view label) const {
  const Row* row = find(label);
  if (row == nullptr) return fail(Errc::Protocol, fmt::format("{}: no {} row", command_, label));
  if (row->fields.size() <= value_column_) {
    return fail(Errc::Protocol,
                fmt::format("{}: reply line {}: {} has no value", command_, row->line, label));
  }
  return std::string_view(row->fields[value_column_]);
}

Result<double> LabelTable::number(std::string_view label) const {
  auto v = value(label);
  if (!v) return std::unexpected(v.error());
  if (auto n = to_number<double>(*v)) return *n;
  return fail(Errc::Protocol,
              fmt::format("{}{} is '{}', not a number", place(label), label, v->substr(0, 40)));
}

Result<int64_t> LabelTable::integer(std::string_view label) const {
  auto v = value(label);
  if (!v) return std::unexpected(v.error());
  if (auto n = to_number<int64_t>(*v)) return *n;
  return fail(Errc::Protocol,
              fmt::format("{}{} is '{}', not an integer", place(label), label, v->substr(0, 40)));
}

std::string LabelTable::place(std::string_view label) const {
  const Row* row = find(label);
  return row ? fmt::format("{}: reply line {}: ", command_, row->line) : command_ + ": ";
}

Result<bool> LabelTable::flag(std::string_view label) const {
  auto v = integer(label);
  if (!v) return std::unexpected(v.error());
  if (*v != 0 && *v != 1) {
    return fail(Errc::Protocol, fmt::format("{}{} is {}, not 0 or 1", place(label), label, *v));
  }
  return *v == 1;
}

Result<VersionInfo> parse_version(const ConsoleReply& reply) {
  LabelTable table(reply);
  VersionInfo v;
  v.model = std::string(table.text("Model").value_or(""));
  for (const std::string& line : reply.lines) {
    auto fields = split_fields(line);
    if (!iequals(fields.front(), "Serial Number")) continue;
    for (const std::string& f : fields) {
      if (f.size() == 12 && std::all_of(f.begin(), f.end(), [](char c) {
            return std::isxdigit(static_cast<unsigned char>(c)) != 0;
          })) {
        v.serial_mac = f;
      }
    }
  }
  for (int part = 0; part < 4; ++part) {
    LabelTable software(reply, size_t(part));
    auto n = software.integer("Software");
    if (!n) {
      if (part >= 2) break;  // major and minor at least
      return std::unexpected(n.error());
    }
    v.software += (part ? "." : "") + std::to_string(*n);
  }
  return v;
}

Result<ChargerState> parse_charger(const ConsoleReply& reply) {
  LabelTable t(reply);
  ChargerState c;
  auto fuel = t.integer("FuelPercent");
  if (!fuel) return std::unexpected(fuel.error());
  if (*fuel < 0 || *fuel > 100) {
    return fail(Errc::Protocol,
                fmt::format("{}: FuelPercent {} is not 0-100", reply.command, *fuel));
  }
  c.fuel_percent = int32_t(*fuel);
  auto charging = t.flag("ChargingActive");
  auto power = t.flag("ExtPwrPresent");
  if (!charging) return std::unexpected(charging.error());
  if (!power) return std::unexpected(power.error());
  c.charging = *charging;
  c.external_power = *power;
  if (t.text("BatteryFailure")) {
    auto failure = t.flag("BatteryFailure");
    if (!failure) return std::unexpected(failure.error());
    c.battery_failure = *failure;
  }
  if (t.text("VBattV")) {
    auto volts = t.number("VBattV");
    if (!volts) return std::unexpected(volts.error());
    c.battery_volts = *volts;
  }
  return c;
}

Result<ErrorState> parse_errors(const ConsoleReply& reply) {
  enum class Block { None, Error, Alert, Other } block = Block::None;
  ErrorState state;
  size_t line = 1;
  for (const std::string& text : reply.lines) {
    ++line;
    if (iequals(text, "Error")) {
      block = Block::Error;
      continue;
    }
    if (iequals(text, "Alert")) {
      block = Block::Alert;
      continue;
    }
    if (block == Block::Other) continue;
    size_t dash = text.find(" - ");
    auto code =
        dash == std::string::npos ? std::nullopt : to_number<int32_t>(trim(text.substr(0, dash)));
    if (!code) {
      if (block == Block::None) continue;  // XV prints free text around its code
      block = Block::Other;                // "USB state" and what follows
      continue;
    }
    if (*code < 200 || *code > 999) return std::unexpected(bad(reply, line, "code out of range"));
    if (*code == 200) continue;
    std::string_view name = trim(std::string_view(text).substr(dash + 3));
    if (name.size() >= 2 && name.front() == '(' && name.back() == ')') {
      name = name.substr(1, name.size() - 2);
    }
    ConsoleFault fault{*code, std::string(name)};
    bool alert = block == Block::Alert || (block == Block::None && *code < 243);
    (alert ? state.alert : state.error) = std::move(fault);
  }
  return state;
}

int32_t LdsScan::valid_count() const {
  return int32_t(std::count_if(readings.begin(), readings.end(),
                               [](const LdsReading& r) { return r.valid(); }));
}

Result<LdsScan> parse_lds_scan(const ConsoleReply& reply) {
  LdsScan scan;
  std::array<bool, 360> seen{};
  size_t count = 0;
  bool header = false, speed = false;
  size_t line = 1;
  for (const std::string& text : reply.lines) {
    ++line;
    auto fields = split_fields(text);
    if (!header) {
      header = istarts_with(fields.front(), "AngleInDegrees");
      if (!header) return std::unexpected(bad(reply, line, "no AngleInDegrees header"));
      continue;
    }
    if (iequals(fields.front(), "ROTATION_SPEED")) {
      auto hz = fields.size() > 1 ? to_number<double>(fields[1]) : std::nullopt;
      if (!hz || *hz < 0 || *hz > 100)
        return std::unexpected(bad(reply, line, "bad ROTATION_SPEED"));
      scan.rotation_hz = *hz;
      speed = true;
      break;
    }
    if (fields.size() < 4) return std::unexpected(bad(reply, line, "a reading needs 4 fields"));
    auto angle = to_number<int32_t>(fields[0]);
    auto mm = to_number<int32_t>(fields[1]);
    auto intensity = to_number<int32_t>(fields[2]);
    auto error = to_number<uint32_t>(fields[3], 16);
    if (!angle || *angle < 0 || *angle >= 360)
      return std::unexpected(bad(reply, line, "bad angle"));
    if (!mm || *mm < 0 || !intensity || *intensity < 0 || !error || *error > 0xffff) {
      return std::unexpected(bad(reply, line, "bad reading"));
    }
    if (seen[size_t(*angle)]) return std::unexpected(bad(reply, line, "angle read twice"));
    seen[size_t(*angle)] = true;
    scan.readings[size_t(*angle)] = LdsReading{*mm, *intensity, uint16_t(*error)};
    ++count;
  }
  if (!header) return fail(Errc::Protocol, reply.command + ": no readings");
  if (count != 360) {
    return fail(Errc::Protocol, fmt::format("{}: {} readings, not 360", reply.command, count));
  }
  if (!speed) return fail(Errc::Protocol, reply.command + ": no ROTATION_SPEED row");
  return scan;
}

Result<MotorState> parse_motors(const ConsoleReply& reply) {
  LabelTable t(reply);
  MotorState m;
  auto left = t.integer("LeftWheel_PositionInMM");
  auto right = t.integer("RightWheel_PositionInMM");
  if (!left) return std::unexpected(left.error());
  if (!right) return std::unexpected(right.error());
  m.left_mm = *left;
  m.right_mm = *right;
  for (auto [label, out] : {std::pair{"LeftWheel_Load%", &m.left_load_percent},
                            std::pair{"RightWheel_Load%", &m.right_load_percent}}) {
    if (!t.text(label)) continue;
    auto load = t.integer(label);
    if (!load) return std::unexpected(load.error());
    *out = int32_t(std::clamp<int64_t>(*load, 0, 100));
  }
  return m;
}

Result<DigitalSensors> parse_digital_sensors(const ConsoleReply& reply) {
  LabelTable t(reply);
  DigitalSensors d;
  auto read = [&](const char* label, bool& out) -> Result<void> {
    auto v = t.flag(label);
    if (!v) return std::unexpected(v.error());
    out = *v;
    return {};
  };
  // The XV names the dock jack SNSR_DC_JACK_CONNECT.
  const char* jack = t.text("SNSR_DC_JACK_IS_IN") ? "SNSR_DC_JACK_IS_IN" : "SNSR_DC_JACK_CONNECT";
  for (auto [label, out] :
       {std::pair{jack, &d.on_dock_power}, std::pair{"SNSR_DUSTBIN_IS_IN", &d.bin_in},
        std::pair{"SNSR_LEFT_WHEEL_EXTENDED", &d.left_wheel_dropped},
        std::pair{"SNSR_RIGHT_WHEEL_EXTENDED", &d.right_wheel_dropped}}) {
    if (auto ok = read(label, *out); !ok) return std::unexpected(ok.error());
  }
  for (const char* bumper :
       {"LSIDEBIT", "LFRONTBIT", "RSIDEBIT", "RFRONTBIT", "LLDSBIT", "RLDSBIT"}) {
    bool optional = std::string_view(bumper).find("LDS") != std::string_view::npos;
    if (optional && !t.text(bumper)) continue;  // the XV has no LDS turret switches
    bool hit = false;
    if (auto ok = read(bumper, hit); !ok) return std::unexpected(ok.error());
    d.bumped = d.bumped || hit;
  }
  return d;
}

Result<AnalogSensors> parse_analog_sensors(const ConsoleReply& reply) {
  // The D series has a unit column between the name and the value; the XV has none.
  const bool d_series = LabelTable(reply).text("DropSensorLeft").has_value();
  LabelTable t(reply, d_series ? 1 : 0);
  AnalogSensors a;
  for (auto [label, out] :
       {std::pair{d_series ? "DropSensorLeft" : "LeftDropInMM", &a.drop_left_mm},
        std::pair{d_series ? "DropSensorRight" : "RightDropInMM", &a.drop_right_mm}}) {
    auto v = t.integer(label);
    if (!v) return std::unexpected(v.error());
    if (*v < 0 || *v > 10'000) {
      return fail(Errc::Protocol,
                  fmt::format("{}{} is {} mm, out of range", t.place(label), label, *v));
    }
    *out = int32_t(*v);
  }
  return a;
}

}  // namespace roboclean::neato_serial
