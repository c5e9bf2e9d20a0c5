// RoboClean's MQTT topic tree (docs/mqtt.md has the table) and Home Assistant's discovery topics.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace roboclean::mqtt_bridge {

/// @p name with every byte outside [A-Za-z0-9_-] as '_': a topic level, an object id.
std::string slug(std::string_view name);

/// A topic a client may ask replies on: no wildcard, no NUL, at most 256 bytes, and not one of
/// ours (state, commands) nor Home Assistant's discovery; `<prefix>/v1/replies/...` is allowed.
bool is_reply_topic(std::string_view topic, std::string_view v1_root, std::string_view discovery);

struct Topics {
  std::string root;       ///< "<topic_prefix>/v1"
  std::string discovery;  ///< "homeassistant"; "" = no discovery
  std::string node;       ///< slug of the client id: the unique ids' prefix "roboclean_<node>_"

  std::string availability() const { return root + "/availability"; }
  std::string fleet_status() const { return root + "/fleet/status"; }
  std::string zones() const { return root + "/zones"; }
  std::string zone_clean(int64_t zone) const {
    return root + "/zones/" + std::to_string(zone) + "/clean";
  }
  std::string task_events() const { return root + "/tasks/events"; }
  std::string task_request() const { return root + "/tasks/request"; }
  std::string alert_events() const { return root + "/alerts/events"; }
  std::string alert_acknowledge(int64_t id) const {
    return root + "/alerts/" + std::to_string(id) + "/acknowledge";
  }
  std::string robot(int64_t id) const { return root + "/robots/" + std::to_string(id); }
  std::string robot_state(int64_t id) const { return robot(id) + "/state"; }
  std::string robot_command(int64_t id) const { return robot(id) + "/command"; }
  std::string robot_ha_state(int64_t id) const { return robot(id) + "/ha/state"; }
  std::string robot_ha_attributes(int64_t id) const { return robot(id) + "/ha/attributes"; }
  std::string robot_ha_command(int64_t id) const { return robot(id) + "/ha/command"; }
  std::string robot_ha_send_command(int64_t id) const { return robot(id) + "/ha/send_command"; }
  std::string sensor(std::string_view name) const { return root + "/sensors/" + slug(name); }
  std::string sensor_state(std::string_view name) const { return sensor(name) + "/state"; }
  std::string sensor_event(std::string_view name) const { return sensor(name) + "/event"; }
  std::string ha_status() const { return discovery + "/status"; }
  /// Every entity's id starts so; it is also the object id of its config topic.
  std::string unique_prefix() const { return "roboclean_" + node + "_"; }
  std::string config_topic(std::string_view component, std::string_view unique_id) const {
    return discovery + "/" + std::string(component) + "/" + std::string(unique_id) + "/config";
  }
};

}  // namespace roboclean::mqtt_bridge
