#include "valetudo_client/valetudo_state.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace roboclean::valetudo {
namespace {

using nlohmann::json;

const char* type_name(const json& j) {
  return j.type_name();
}

Error wrong(std::string_view robot, const std::string& field, std::string_view want,
            const json& got) {
  return Error{Errc::Protocol, fmt::format("{}: field '{}': expected {}, got {}", robot, field,
                                           want, type_name(got))};
}

// An optional string member; a wrong type is an error.
Result<std::string> string_at(const json& o, const char* key, const std::string& path,
                              std::string_view robot) {
  auto it = o.find(key);
  if (it == o.end() || it->is_null()) return std::string();
  if (!it->is_string()) return std::unexpected(wrong(robot, path + key, "string", *it));
  return it->get<std::string>();
}

Result<std::optional<RobotPoint>> point_entity(const json& e, const std::string& path,
                                               std::string_view robot) {
  auto p = e.find("points");
  if (p == e.end()) return std::nullopt;
  if (!p->is_array() || p->size() < 2 || !(*p)[0].is_number() || !(*p)[1].is_number())
    return std::unexpected(wrong(robot, path + "points", "[x, y] numbers", *p));
  return RobotPoint{(*p)[0].get<double>(), (*p)[1].get<double>()};
}

}  // namespace

Result<Attributes> parse_attributes(const json& reply, std::string_view robot) {
  if (!reply.is_array()) return std::unexpected(wrong(robot, "attributes", "array", reply));
  Attributes a;
  bool have_status = false;
  for (size_t i = 0; i < reply.size(); ++i) {
    const json& at = reply[i];
    const std::string path = fmt::format("attributes[{}].", i);
    if (!at.is_object()) return std::unexpected(wrong(robot, path, "object", at));
    auto cls = string_at(at, "__class", path, robot);
    if (!cls) return std::unexpected(cls.error());
    if (*cls == "StatusStateAttribute") {
      auto v = string_at(at, "value", path, robot);
      auto f = string_at(at, "flag", path, robot);
      if (!v) return std::unexpected(v.error());
      if (!f) return std::unexpected(f.error());
      a.status = *v;
      a.flag = *f;
      have_status = !v->empty();
      if (auto e = at.find("error"); e != at.end() && e->is_object()) {
        auto m = string_at(*e, "message", path + "error.", robot);
        if (!m) return std::unexpected(m.error());
        a.error = *m;
      }
    } else if (*cls == "BatteryStateAttribute") {
      auto l = at.find("level");
      if (l == at.end() || !l->is_number())
        return std::unexpected(wrong(robot, path + "level", "number", l == at.end() ? json() : *l));
      a.battery = int32_t(std::clamp(l->get<double>(), 0.0, 100.0));
      auto f = string_at(at, "flag", path, robot);
      if (!f) return std::unexpected(f.error());
      a.battery_flag = *f;
    } else if (*cls == "AttachmentStateAttribute") {
      auto t = string_at(at, "type", path, robot);
      if (!t) return std::unexpected(t.error());
      auto att = at.find("attached");
      if (*t == "dustbin" && att != at.end()) {
        if (!att->is_boolean())
          return std::unexpected(wrong(robot, path + "attached", "boolean", *att));
        a.dustbin = att->get<bool>();
      }
    }
  }
  if (!have_status)
    return fail(Errc::Protocol,
                fmt::format("{}: no StatusStateAttribute in the attributes", robot));
  return a;
}

Result<MapPose> parse_map_pose(const json& map, std::string_view robot) {
  if (!map.is_object()) return std::unexpected(wrong(robot, "map", "object", map));
  MapPose pose;
  if (auto meta = map.find("metaData"); meta != map.end() && meta->is_object()) {
    if (auto id = meta->find("vendorMapId"); id != meta->end() && !id->is_null()) {
      if (id->is_string())
        pose.map_id = id->get<std::string>();
      else if (id->is_number_integer())
        pose.map_id = std::to_string(id->get<int64_t>());
      else
        return std::unexpected(wrong(robot, "map.metaData.vendorMapId", "string or integer", *id));
    }
  }
  auto entities = map.find("entities");
  if (entities == map.end()) return pose;
  if (!entities->is_array())
    return std::unexpected(wrong(robot, "map.entities", "array", *entities));
  for (size_t i = 0; i < entities->size(); ++i) {
    const json& e = (*entities)[i];
    const std::string path = fmt::format("map.entities[{}].", i);
    if (!e.is_object()) return std::unexpected(wrong(robot, path, "object", e));
    // The type is read in place: GCC 12 at -O3 mistakes a copied short string here for a free
    // of a non-heap object (-Wfree-nonheap-object).
    auto t = e.find("type");
    if (t == e.end() || t->is_null()) continue;
    if (!t->is_string()) return std::unexpected(wrong(robot, path + "type", "string", *t));
    const std::string& type = t->get_ref<const std::string&>();
    if (type != "robot_position" && type != "charger_location") continue;
    auto p = point_entity(e, path, robot);
    if (!p) return std::unexpected(p.error());
    if (type == "charger_location") {
      pose.charger = *p;
      continue;
    }
    pose.robot = *p;
    if (auto m = e.find("metaData"); m != e.end() && m->is_object()) {
      if (auto angle = m->find("angle"); angle != m->end() && angle->is_number())
        pose.angle = angle->get<double>();
    }
  }
  return pose;
}

Result<int32_t> parse_zone_count(const json& properties, std::string_view robot) {
  if (!properties.is_object())
    return std::unexpected(wrong(robot, "ZoneCleaningCapability/properties", "object", properties));
  auto zc = properties.find("zoneCount");
  if (zc == properties.end() || !zc->is_object()) return 1;
  auto max = zc->find("max");
  if (max == zc->end()) return 1;
  if (!max->is_number_integer())
    return std::unexpected(wrong(robot, "zoneCount.max", "integer", *max));
  return int32_t(std::clamp<int64_t>(max->get<int64_t>(), 1, 100));
}

Result<Events> parse_events(const json& events, std::string_view robot) {
  if (!events.is_array()) return std::unexpected(wrong(robot, "events", "array", events));
  Events out;
  for (size_t i = 0; i < events.size(); ++i) {
    const json& e = events[i];
    const std::string path = fmt::format("events[{}].", i);
    if (!e.is_object()) return std::unexpected(wrong(robot, path, "object", e));
    auto cls = e.find("__class");
    if (cls == e.end() || !cls->is_string() || *cls != "DustBinFullValetudoEvent") continue;
    auto processed = e.find("processed");
    if (processed != e.end() && !processed->is_boolean())
      return std::unexpected(wrong(robot, path + "processed", "boolean", *processed));
    if (processed != e.end() && processed->get<bool>()) continue;
    auto id = e.find("id");
    if (id == e.end() || !id->is_string())
      return std::unexpected(wrong(robot, path + "id", "string", id == e.end() ? json() : *id));
    out.bin_full.push_back(id->get<std::string>());
  }
  return out;
}

RobotStatus to_status(const Attributes& a) {
  RobotStatus s;
  s.charge = std::max(a.battery, 0);
  s.charging = a.battery_flag == "charging";
  const std::string& v = a.status;
  // A job still open while the robot is back on its dock (to recharge) or on its way there.
  const bool resumable = a.flag == "resumable";
  if (v == "cleaning") {
    s.state = RobotState::Busy;
    s.action = a.flag == "spot"                          ? RobotAction::SpotCleaning
               : a.flag == "zone" || a.flag == "segment" ? RobotAction::MapCleaning
                                                         : RobotAction::HouseCleaning;
  } else if (v == "returning") {
    s.state = RobotState::Busy;
    s.action = resumable ? RobotAction::SuspendedCleaning : RobotAction::Docking;
  } else if (v == "docked") {
    s.docked = true;
    s.state = resumable ? RobotState::Busy : RobotState::Idle;
    if (resumable) s.action = RobotAction::SuspendedCleaning;
  } else if (v == "idle") {
    s.state = RobotState::Idle;
  } else if (v == "paused") {
    s.state = RobotState::Paused;
  } else if (v == "manual_control") {
    s.state = RobotState::Busy;  // someone drives it: not ours to send
    s.action = RobotAction::ManualCleaning;
  } else if (v == "moving") {
    s.state = RobotState::Busy;  // on its way to a go-to target
    s.action = RobotAction::None;
  } else if (v == "error") {
    s.state = RobotState::Error;
    s.error = a.error.empty() ? "valetudo_error" : a.error;
  } else {
    s.state = RobotState::Invalid;
  }
  s.commands.start = s.state == RobotState::Idle || s.state == RobotState::Paused;
  s.commands.stop = s.state == RobotState::Busy || s.state == RobotState::Paused;
  s.commands.pause = s.state == RobotState::Busy && s.action != RobotAction::Docking;
  s.commands.resume = s.state == RobotState::Paused;
  s.commands.go_to_base = !s.docked;
  return s;
}

}  // namespace roboclean::valetudo
