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
// [speech] and [[speech.microphone]] (config_speech.cpp).
void parse_speech(Section s, DaemonConfig& c);

}  // namespace roboclean::config
