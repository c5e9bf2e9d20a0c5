// Home Assistant MQTT discovery: one retained config per entity, per-entity topics
// (<discovery>/<component>/<unique_id>/config), full key names, one HA device per robot, per NIR
// sensor and for the fleet. Pure: the bridge publishes what these return.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "agents/fleet.hpp"
#include "daemon/mqtt/topics.hpp"

namespace roboclean::mqtt_bridge {

struct EntityConfig {
  std::string component;  ///< vacuum, sensor, binary_sensor, event, button
  std::string unique_id;
  nlohmann::json config;
  std::string topic(const Topics& t) const { return t.config_topic(component, unique_id); }
};

struct SensorEntry {
  std::string name;
  std::optional<ZoneId> zone;
  std::optional<RobotId> robot;
};

/// HA's vacuum state of a robot: cleaning, docked, paused, idle, returning or error.
const char* ha_vacuum_state(const RobotView& robot);

std::vector<EntityConfig> fleet_entities(const Topics& t, const std::string& version,
                                         const std::vector<Zone>& zones);
std::vector<EntityConfig> robot_entities(const Topics& t, const std::string& version,
                                         const RobotView& robot);
std::vector<EntityConfig> sensor_entities(const Topics& t, const std::string& version,
                                          const SensorEntry& sensor);

}  // namespace roboclean::mqtt_bridge
