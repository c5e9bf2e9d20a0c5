// Valetudo's v2 replies (state attributes, the map's entities, capability properties) read into
// our terms: tolerant of unknown attributes and fields, strict about wrong types, and every
// error names the robot and the field.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agents/robot_status.hpp"
#include "base/result.hpp"
#include "valetudo_client/calibration.hpp"

namespace roboclean::valetudo {

// StatusStateAttribute, BatteryStateAttribute and the dust bin attachment.
struct Attributes {
  std::string status;    // error, docked, idle, returning, cleaning, paused, manual_control, moving
  std::string flag;      // none, zone, segment, spot, target, resumable, mapping
  std::string error;     // the error's message, when status is error
  int32_t battery = -1;  // percent; -1 when the robot did not report it
  std::string battery_flag;     // none, charging, discharging, charged
  std::optional<bool> dustbin;  // attached?
};

// From the map: where the robot and its charger are (robot frame, cm) and which map it is.
struct MapPose {
  std::optional<RobotPoint> robot;
  std::optional<double> angle;  // degrees, 0 = up the screen, clockwise
  std::optional<RobotPoint> charger;
  std::string map_id;  // metaData.vendorMapId as text; "" when the robot gives none
};

// From /api/v2/events: the dust-bin-full events nobody has dismissed yet (their ids).
struct Events {
  std::vector<std::string> bin_full;
};

// @p robot names the robot in errors ("robot 2 (http://10.20.0.51)").
Result<Attributes> parse_attributes(const nlohmann::json& reply, std::string_view robot);
Result<MapPose> parse_map_pose(const nlohmann::json& map, std::string_view robot);
// ZoneCleaningCapability/properties: zoneCount.max (1 when absent).
Result<int32_t> parse_zone_count(const nlohmann::json& properties, std::string_view robot);
Result<Events> parse_events(const nlohmann::json& events, std::string_view robot);

// The attributes in the agents' terms (Neato's state vocabulary, agents/robot_status.hpp).
RobotStatus to_status(const Attributes& a);

}  // namespace roboclean::valetudo
