// Robot state replies (neato-api.md §5) into RobotStatus, tolerant of unknown and missing
// optional fields, strict about wrong types.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "agents/robot_status.hpp"
#include "base/result.hpp"

namespace roboclean::neato {

struct NeatoState {
  RobotStatus status;
  std::map<std::string, std::string> services;  // availableServices: name -> version
  int32_t category = 0;                         // cleaning.category
  std::string map_id;                           // cleaning.mapId
  std::string boundary_id;                      // cleaning.boundary.id during a zone clean
  std::string model;                            // meta.modelName
  std::string firmware;                         // meta.firmware
};

// Parses a reply that carries the robot state; @p robot names the robot in errors.
// Errc::Protocol when the state is missing or a field has the wrong type.
Result<NeatoState> parse_state(const nlohmann::json& reply, std::string_view robot);

// What an error or alert code means, for people ("" for no error, a generic text if unknown).
std::string describe_code(std::string_view code);

}  // namespace roboclean::neato
