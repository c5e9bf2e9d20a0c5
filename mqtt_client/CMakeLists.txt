# Adapter: an MQTT 5 broker connection on libmosquitto (Debian's libmosquitto-dev), behind the
# MqttLink port, with a bounded outbox and a client that is built again after any error.
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
roboclean_component(mqtt DIR mqtt_client
  USES base
  SOURCES
    link_options.cpp
    mosquitto_link.cpp
    outbox.cpp
  LINKS PkgConfig::MOSQUITTO spdlog::spdlog fmt::fmt Threads::Threads)
