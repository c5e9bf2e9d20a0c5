#include "neato_client/state_parser.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <utility>

namespace roboclean::neato {
namespace {

using nlohmann::json;

const char* type_name(const json& v) {
  if (v.is_number_integer()) return "integer";
  return v.type_name();
}

// Reads optional fields of one object; the first type error is kept and reported.
class Reader {
 public:
  Reader(const json& object, std::string path, std::string_view robot, std::string& error)
      : object_(object), path_(std::move(path)), robot_(robot), error_(error) {}

  const json* get(const char* key) const {
    if (!object_.is_object()) return nullptr;
    auto it = object_.find(key);
    return it == object_.end() || it->is_null() ? nullptr : &*it;
  }
  void wrong(const char* key, const char* expected, const json& v) const {
    if (error_.empty())
      error_ = fmt::format("robot {}: field '{}{}': expected {}, got {}", robot_, path_, key,
                           expected, type_name(v));
  }
  void integer(const char* key, int32_t& out) const {
    if (const json* v = get(key)) {
      if (v->is_number_integer())
        out = int32_t(std::clamp<int64_t>(v->get<int64_t>(), -1, 1 << 30));
      else
        wrong(key, "integer", *v);
    }
  }
  void boolean(const char* key, bool& out) const {
    if (const json* v = get(key)) {
      if (v->is_boolean())
        out = v->get<bool>();
      else
        wrong(key, "boolean", *v);
    }
  }
  void string(const char* key, std::string& out) const {
    if (const json* v = get(key)) {
      if (v->is_string())
        out = v->get<std::string>();
      else
        wrong(key, "string", *v);
    }
  }
  Reader object(const char* key) const {
    static const json kEmpty = json::object();
    const json* v = get(key);
    if (v != nullptr && !v->is_object()) wrong(key, "object", *v);
    return Reader(v != nullptr && v->is_object() ? *v : kEmpty, path_ + key + ".", robot_, error_);
  }
  const json& raw() const { return object_; }

 private:
  const json& object_;
  std::string path_;
  std::string_view robot_;
  std::string& error_;
};

// "ui_alert_invalid" is how old firmware says "nothing to report" (neato-api.md §5.4).
std::string no_invalid(std::string code) {
  return code == "ui_alert_invalid" ? "" : code;
}

}  // namespace

Result<NeatoState> parse_state(const json& reply, std::string_view robot) {
  if (!reply.is_object())
    return fail(Errc::Protocol,
                fmt::format("robot {}: reply is {}, not an object", robot, type_name(reply)));
  std::string error;
  Reader top(reply, "", robot, error);
  if (top.get("state") == nullptr)
    return fail(Errc::Protocol, fmt::format("robot {}: reply carries no robot state", robot));

  NeatoState out;
  RobotStatus& s = out.status;
  int32_t state = 0, action = 0, charge = 0;
  top.integer("state", state);
  top.integer("action", action);
  s.state = state >= 0 && state <= 4 ? RobotState(state) : RobotState::Invalid;
  s.action = action >= 0 && action <= 15 ? RobotAction(action) : RobotAction::None;
  top.string("error", s.error);
  top.string("alert", s.alert);
  s.error = no_invalid(s.error);
  s.alert = no_invalid(s.alert);

  Reader details = top.object("details");
  details.integer("charge", charge);
  s.charge = std::clamp(charge, 0, 100);
  details.boolean("isDocked", s.docked);
  details.boolean("isCharging", s.charging);

  Reader cmds = top.object("availableCommands");
  cmds.boolean("start", s.commands.start);
  cmds.boolean("stop", s.commands.stop);
  cmds.boolean("pause", s.commands.pause);
  cmds.boolean("resume", s.commands.resume);
  cmds.boolean("goToBase", s.commands.go_to_base);

  Reader cleaning = top.object("cleaning");
  cleaning.integer("category", out.category);
  cleaning.string("mapId", out.map_id);
  cleaning.object("boundary").string("id", out.boundary_id);

  Reader meta = top.object("meta");
  meta.string("modelName", out.model);
  meta.string("firmware", out.firmware);

  Reader services = top.object("availableServices");
  for (const auto& [name, version] : services.raw().items()) {
    if (version.is_string())
      out.services[name] = version.get<std::string>();
    else if (!version.is_null())
      services.wrong(name.c_str(), "string", version);
  }
  if (!error.empty()) return fail(Errc::Protocol, error);
  return out;
}

std::string describe_code(std::string_view code) {
  if (code.empty() || code == "ui_alert_invalid") return "";
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 22> kPrefixes = {{
      {"ui_error_battery", "battery fault: check or replace the battery"},
      {"ui_error_check_battery", "battery fault: check the battery switch"},
      {"batt_", "battery or charge base problem"},
      {"ui_error_dust_bin", "dust bin problem: check the bin"},
      {"ui_alert_dust_bin_full", "dust bin full: empty it"},
      {"dustbin_full", "dust bin full: empty it"},
      {"dustbin_missing", "dust bin missing"},
      {"ui_error_brush", "brush stuck or overloaded: clear the brush"},
      {"maint_brush_change", "maintenance: replace the brush"},
      {"maint_filter_change", "maintenance: replace the filter"},
      {"maint_", "mechanical fault: clear the robot"},
      {"ui_error_navigation", "navigation problem: clear the robot's path"},
      {"nav_floorplan", "floor plan problem: the robot cannot use its map"},
      {"nav_", "navigation problem: clear the robot's path"},
      {"ui_error_lds", "laser distance sensor problem"},
      {"lds_", "laser distance sensor problem"},
      {"ui_error_picked_up", "robot picked up: put it back on the floor"},
      {"gen_picked_up", "robot picked up: put it back on the floor"},
      {"ui_alert_recovering_location", "recovering its location"},
      {"clean_completed_to_start", "cleaning run completed"},
      {"clean_incomplete_to_start", "cleaning run not completed"},
      {"not_on_charge_base", "the robot must be on its charge base"},
  }};
  for (const auto& [prefix, text] : kPrefixes)
    if (code.starts_with(prefix)) return std::string(text);
  if (code.starts_with("ui_error_")) return "robot fault: " + std::string(code.substr(9));
  if (code.starts_with("ui_alert_")) return "robot notice: " + std::string(code.substr(9));
  return "robot reports " + std::string(code);
}

}  // namespace roboclean::neato
