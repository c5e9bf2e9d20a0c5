#include "daemon/mqtt/discovery.hpp"

#include <fmt/format.h>

namespace roboclean::mqtt_bridge {

using nlohmann::json;

namespace {

std::string fleet_device_id(const Topics& t) {
  return "roboclean_" + t.node;
}

// What every entity carries: availability, origin, QoS and its id.
json base(const Topics& t, const std::string& version, const std::string& unique_id, json device) {
  return {{"unique_id", unique_id},
          {"availability", json::array({{{"topic", t.availability()}}})},
          {"origin",
           {{"name", "RoboClean"},
            {"sw_version", version},
            {"support_url", "https://github.com/roboclean/roboclean"}}},
          {"device", std::move(device)},
          {"qos", 1}};
}

json member_of(const std::string& id) {
  return {{"identifiers", json::array({id})}};
}

EntityConfig entity(const Topics& t, const std::string& version, std::string component,
                    std::string suffix, json device, json fields) {
  EntityConfig e{std::move(component), t.unique_prefix() + suffix, {}};
  e.config = base(t, version, e.unique_id, std::move(device));
  e.config.update(fields);
  return e;
}

}  // namespace

const char* ha_vacuum_state(const RobotView& robot) {
  if (!robot.online || !robot.status) return "error";
  const RobotStatus& s = *robot.status;
  switch (s.state) {
    case RobotState::Error:
    case RobotState::Invalid:
      return "error";
    case RobotState::Paused:
      return "paused";
    case RobotState::Busy:
      return s.action == RobotAction::Docking ? "returning" : "cleaning";
    case RobotState::Idle:
      return s.docked || s.charging ? "docked" : "idle";
  }
  return "error";
}

std::vector<EntityConfig> fleet_entities(const Topics& t, const std::string& version,
                                         const std::vector<Zone>& zones) {
  const std::string id = fleet_device_id(t);
  json device{{"identifiers", json::array({id})},
              {"name", "RoboClean fleet"},
              {"manufacturer", "RoboClean"},
              {"model", "robocleand"},
              {"sw_version", version}};
  std::vector<EntityConfig> out;
  auto count = [&](std::string suffix, std::string name, std::string key, std::string icon) {
    out.push_back(entity(t, version, "sensor", std::move(suffix),
                         out.empty() ? device : member_of(id),
                         {{"name", std::move(name)},
                          {"state_topic", t.fleet_status()},
                          {"value_template", "{{ value_json." + key + " }}"},
                          {"state_class", "measurement"},
                          {"icon", std::move(icon)}}));
  };
  count("open_tasks", "Open tasks", "open_tasks", "mdi:format-list-checks");
  count("overdue_tasks", "Overdue tasks", "overdue_tasks", "mdi:clock-alert");
  count("open_alerts", "Open allergen alerts", "open_alerts", "mdi:alert-octagon");
  for (const Zone& z : zones) {
    out.push_back(entity(t, version, "button", fmt::format("zone_{}_clean", z.id), member_of(id),
                         {{"name", "Clean " + z.name},
                          {"command_topic", t.zone_clean(z.id)},
                          {"payload_press", "PRESS"},
                          {"retain", false},
                          {"icon", "mdi:broom"}}));
  }
  return out;
}

std::vector<EntityConfig> robot_entities(const Topics& t, const std::string& version,
                                         const RobotView& robot) {
  const std::string id = t.unique_prefix() + fmt::format("robot_{}", robot.id);
  json device{{"identifiers", json::array({id})},
              {"name", robot.name.empty() ? fmt::format("Robot {}", robot.id) : robot.name},
              {"model", robot.model.empty() ? "robot vacuum" : robot.model},
              {"via_device", fleet_device_id(t)}};
  const std::string prefix = fmt::format("robot_{}_", robot.id);
  std::vector<EntityConfig> out;
  out.push_back(
      entity(t, version, "vacuum", prefix + "vacuum", device,
             {{"name", nullptr},
              {"state_topic", t.robot_ha_state(robot.id)},
              {"command_topic", t.robot_ha_command(robot.id)},
              {"send_command_topic", t.robot_ha_send_command(robot.id)},
              {"json_attributes_topic", t.robot_ha_attributes(robot.id)},
              {"supported_features", json::array({"start", "pause", "stop", "return_home", "status",
                                                  "locate", "send_command"})}}));
  out.push_back(entity(t, version, "sensor", prefix + "battery", member_of(id),
                       {{"name", "Battery"},
                        {"state_topic", t.robot_state(robot.id)},
                        {"value_template", "{{ value_json.battery }}"},
                        {"device_class", "battery"},
                        {"state_class", "measurement"},
                        {"unit_of_measurement", "%"},
                        {"entity_category", "diagnostic"}}));
  out.push_back(entity(t, version, "binary_sensor", prefix + "charging", member_of(id),
                       {{"name", "Charging"},
                        {"state_topic", t.robot_state(robot.id)},
                        {"value_template", "{{ 'ON' if value_json.charging else 'OFF' }}"},
                        {"device_class", "battery_charging"},
                        {"entity_category", "diagnostic"}}));
  return out;
}

std::vector<EntityConfig> sensor_entities(const Topics& t, const std::string& version,
                                          const SensorEntry& sensor) {
  const std::string id = t.unique_prefix() + "sensor_" + slug(sensor.name);
  json device{{"identifiers", json::array({id})},
              {"name", "NIR sensor " + sensor.name},
              {"manufacturer", "Spectral Engines"},
              {"model", "NIRONE S2.0"},
              {"via_device", fleet_device_id(t)}};
  const std::string prefix = "sensor_" + slug(sensor.name) + "_";
  std::vector<EntityConfig> out;
  out.push_back(entity(t, version, "sensor", prefix + "status", device,
                       {{"name", "Status"},
                        {"state_topic", t.sensor_state(sensor.name)},
                        {"value_template", "{{ value_json.status }}"},
                        {"entity_category", "diagnostic"}}));
  out.push_back(entity(t, version, "binary_sensor", prefix + "allergen", member_of(id),
                       {{"name", "Allergen"},
                        {"state_topic", t.sensor_state(sensor.name)},
                        {"value_template", "{{ 'ON' if value_json.allergen else 'OFF' }}"},
                        {"device_class", "safety"}}));
  out.push_back(
      entity(t, version, "event", prefix + "hit", member_of(id),
             {{"name", "Allergen hit"},
              {"state_topic", t.sensor_event(sensor.name)},
              {"event_types", json::array({"allergen_detected", "allergen_acknowledged"})},
              {"icon", "mdi:peanut"}}));
  return out;
}

}  // namespace roboclean::mqtt_bridge
