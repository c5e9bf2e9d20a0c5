# The fleet on MQTT: Home Assistant discovery, the v1 topic tree, and commands from the broker
# through the control API's handlers. The broker connection is the mqtt component's.
roboclean_component(mqtt_bridge DIR daemon/mqtt
  USES agents api base mqtt store
  SOURCES discovery.cpp inbound.cpp mqtt_bridge.cpp topics.cpp
  LINKS nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
