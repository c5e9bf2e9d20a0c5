// What a command means, whoever said it: the parser's output and the executor's input.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "agents/task.hpp"
#include "agents/zone.hpp"
#include "base/time.hpp"

namespace roboclean::speech {

enum class IntentKind : uint8_t {
  Clean,          ///< one task per zone
  Negated,        ///< "don't clean …": nothing is created, the reply says so
  Cancel,         ///< cancel the open tasks of zones, or one task by id
  Query,          ///< answered in words from the fleet
  Control,        ///< pause, resume, stop, send home: one robot or the team
  Confirm,        ///< "yes": carries out what waits for a confirmation
  Deny,           ///< "no", "never mind": drops it
  Help,           ///< "what can you say"
  NotUnderstood,  ///< changes nothing; suggestions name the closest zones or commands
};

enum class QueryKind : uint8_t { Where, Doing, Battery, Remaining, Alerts, Team };
enum class ControlKind : uint8_t { Pause, Resume, Stop, SendHome };

struct Intent {
  IntentKind kind = IntentKind::NotUnderstood;
  std::vector<ZoneId> zones;          ///< Clean, Negated, Cancel: in the order said, no repeats
  std::optional<int32_t> priority;    ///< Clean: nullopt = the speech default
  std::optional<TimePoint> deadline;  ///< Clean: nullopt = the default deadline
  std::optional<RobotId> robot;       ///< the robot named (or the microphone's)
  bool team = false;                  ///< Query, Control: every robot
  bool here = false;                  ///< "here" was resolved through the microphone's zone
  std::optional<TaskId> task;         ///< Cancel: "cancel task 12"
  QueryKind query = QueryKind::Team;
  ControlKind control = ControlKind::Stop;
  std::vector<std::string> suggestions;  ///< NotUnderstood: what could have been meant
  std::string reason;                    ///< NotUnderstood: why, in words
};

const char* to_string(IntentKind kind);
const char* to_string(QueryKind kind);
const char* to_string(ControlKind kind);

/// One line that says everything the intent holds, for logs, the API and the benchmark's
/// comparison: "clean zones=2,3 priority=0 robot=2", "control stop team".
std::string describe(const Intent& intent);

}  // namespace roboclean::speech
