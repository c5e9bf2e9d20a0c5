// Home Assistant's MQTT discovery schema for the platforms RoboClean announces, written from HA's
// documentation (integrations/mqtt, vacuum.mqtt, sensor.mqtt, binary_sensor.mqtt, button.mqtt,
// event.mqtt), independently of the code that builds the configs. Stricter than HA in one way:
// a key HA does not know is a problem here (HA would ignore it, so it is a typo).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace roboclean::testing {

inline std::vector<std::string> ha_schema_problems(const std::string& component,
                                                   const std::string& topic,
                                                   const nlohmann::json& c,
                                                   const std::string& discovery_prefix,
                                                   const std::string& unique_prefix) {
  std::vector<std::string> p;
  auto need = [&](const char* key) {
    if (!c.contains(key)) p.push_back(std::string("missing ") + key);
  };
  if (!c.is_object()) return {"not a JSON object"};
  const std::set<std::string> common{"unique_id",
                                     "name",
                                     "availability",
                                     "availability_mode",
                                     "availability_topic",
                                     "payload_available",
                                     "payload_not_available",
                                     "device",
                                     "origin",
                                     "qos",
                                     "icon",
                                     "entity_category",
                                     "enabled_by_default",
                                     "default_entity_id",
                                     "encoding",
                                     "json_attributes_topic",
                                     "json_attributes_template",
                                     "object_id"};
  std::map<std::string, std::set<std::string>> own{
      {"vacuum",
       {"state_topic", "command_topic", "send_command_topic", "set_fan_speed_topic",
        "fan_speed_list", "supported_features", "payload_start", "payload_stop", "payload_pause",
        "payload_return_to_base", "payload_clean_spot", "payload_locate", "retain"}},
      {"sensor",
       {"state_topic", "value_template", "device_class", "state_class", "unit_of_measurement",
        "expire_after", "force_update", "suggested_display_precision", "options",
        "last_reset_value_template"}},
      {"binary_sensor",
       {"state_topic", "value_template", "device_class", "payload_on", "payload_off",
        "expire_after", "force_update", "off_delay"}},
      {"button", {"command_topic", "command_template", "payload_press", "retain", "device_class"}},
      {"event", {"state_topic", "value_template", "event_types", "device_class"}},
  };
  if (!own.contains(component)) return {"unknown platform " + component};
  for (const auto& [key, value] : c.items()) {
    if (!common.contains(key) && !own[component].contains(key)) p.push_back("unknown key " + key);
    if (key.ends_with("_topic")) {
      if (!value.is_string() || value.get<std::string>().empty()) {
        p.push_back(key + " is not a topic");
      } else if (value.get<std::string>().find_first_of("+#") != std::string::npos) {
        p.push_back(key + " has a wildcard");
      }
    }
  }
  need("unique_id");
  std::string uid = c.value("unique_id", "");
  if (!uid.starts_with(unique_prefix)) p.push_back("unique_id without the node's prefix");
  if (uid.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
      std::string::npos) {
    p.push_back("unique_id is not a valid object id");
  }
  if (topic != discovery_prefix + "/" + component + "/" + uid + "/config")
    p.push_back("config topic is not <prefix>/<component>/<unique_id>/config");
  if (c.contains("name") && !c["name"].is_string() && !c["name"].is_null())
    p.push_back("name is neither a string nor null");
  if (!c.contains("availability") || !c["availability"].is_array() || c["availability"].empty()) {
    p.push_back("no availability list");
  } else {
    for (const auto& a : c["availability"]) {
      std::string t = a.value("topic", "");
      if (t.empty() || t.find_first_of("+#") != std::string::npos)
        p.push_back("availability topic missing or wild");
    }
  }
  if (!c.contains("origin") || !c["origin"].is_object() || !c["origin"].contains("name"))
    p.push_back("origin without a name");
  if (!c.contains("device") || !c["device"].contains("identifiers") ||
      !c["device"]["identifiers"].is_array() || c["device"]["identifiers"].empty()) {
    p.push_back("device without identifiers");
  }
  if (c.contains("qos") && (!c["qos"].is_number_integer() || c["qos"] < 0 || c["qos"] > 2))
    p.push_back("qos not 0, 1 or 2");
  if (c.contains("entity_category") && c["entity_category"] != "diagnostic" &&
      c["entity_category"] != "config") {
    p.push_back("entity_category not config or diagnostic");
  }
  if (component == "vacuum") {
    const std::set<std::string> features{"start",     "stop",        "pause",  "return_home",
                                         "battery",   "status",      "locate", "clean_spot",
                                         "fan_speed", "send_command"};
    need("command_topic");
    for (const auto& f : c.value("supported_features", nlohmann::json::array())) {
      if (!f.is_string() || !features.contains(f.get<std::string>()))
        p.push_back("unknown vacuum feature " + f.dump());
      if (f == "status" && !c.contains("state_topic")) p.push_back("status without state_topic");
      if (f == "send_command" && !c.contains("send_command_topic"))
        p.push_back("send_command without send_command_topic");
    }
  } else if (component == "sensor" || component == "binary_sensor" || component == "event") {
    need("state_topic");
  } else if (component == "button") {
    need("command_topic");
  }
  if (component == "sensor" && c.contains("state_class") &&
      !std::set<std::string>{"measurement", "total", "total_increasing"}.contains(
          c["state_class"].get<std::string>())) {
    p.push_back("state_class unknown");
  }
  if (component == "sensor" && c.value("device_class", "") == "battery" &&
      c.value("unit_of_measurement", "") != "%") {
    p.push_back("a battery sensor is in %");
  }
  if (component == "binary_sensor" && c.contains("device_class") &&
      !std::set<std::string>{"battery", "battery_charging", "problem", "safety", "running",
                             "connectivity", "moving", "gas", "smoke"}
           .contains(c["device_class"].get<std::string>())) {
    p.push_back("binary_sensor device_class unknown");
  }
  if (component == "event") {
    if (!c.contains("event_types") || !c["event_types"].is_array() || c["event_types"].empty())
      p.push_back("event without event_types");
  }
  return p;
}

}  // namespace roboclean::testing
