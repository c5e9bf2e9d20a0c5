// The command language: one parser for voice, the text endpoint, the dashboard and the CLI.
// Pure: the zones, the robots and the time come in as data (time is never read here).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agents/task.hpp"
#include "agents/zone.hpp"
#include "base/time.hpp"
#include "speech/language/intent.hpp"

namespace roboclean::speech {

struct RobotName {
  RobotId id = 0;
  std::string name;  ///< what people call it besides "robot N" ("Botvac one"); may be empty
};

struct ParseContext {
  std::vector<Zone> zones;
  std::vector<RobotName> robots;
  TimePoint now{};                    ///< for "by 3 pm" and "within 20 minutes"
  std::optional<ZoneId> here_zone;    ///< the microphone's zone: "clean here"
  std::optional<RobotId> here_robot;  ///< the microphone's robot: "stop", "where are you"
};

/// The words that start a command when heard ("robo clean"); stripped by parse_command.
inline constexpr std::string_view kWakePhrase = "robo clean";

/// What @p text means. Never fails: anything else is IntentKind::NotUnderstood with a reason
/// and suggestions. Team-wide control is returned as such; asking for a confirmation is the
/// executor's business.
Intent parse_command(std::string_view text, const ParseContext& context);

}  // namespace roboclean::speech
