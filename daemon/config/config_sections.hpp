// Section parsers shared by config_parse.cpp and config_backend.cpp.
#pragma once

#include "daemon/config/config_load.hpp"
#include "daemon/config/config_reader.hpp"

namespace roboclean::config {

void parse_backend(Section s, const Environment& env, DaemonConfig& c);
// [factory]: the map for estimates with real robots, and the zones file.
void parse_factory(Section s, DaemonConfig& c);
void parse_schedule(Section& top, DaemonConfig& c);
void parse_sensors(Section& top, DaemonConfig& c);
// [mqtt] (config_mqtt.cpp).
void parse_mqtt(Section s, const Environment& env, DaemonConfig& c);
// Reads a secret named by <base>_credential or <base>_file (config_backend.cpp).
SecretRef secret_ref(Section& s, const std::string& base, bool required);
Secret resolve(Section& s, const std::string& base, const SecretRef& ref, const Environment& env);
// [speech] and [[speech.microphone]] (config_speech.cpp).
void parse_speech(Section s, DaemonConfig& c);

}  // namespace roboclean::config
