// Carries out what a sentence means (speech/language) and says what was done: tasks through the
// intake, cancellations, answers from the fleet and the store, robot commands through the
// RobotControlPort, with a yes/no confirmation per speaker for team-wide commands. Runs on the
// agents' executor, like every API handler.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agents/fleet.hpp"
#include "base/clock.hpp"
#include "daemon/api/robot_control_port.hpp"
#include "daemon/api/service_port.hpp"
#include "daemon/store/store.hpp"
#include "speech/language/intent.hpp"

namespace roboclean::api {

/// Who speaks: the session keeps a confirmation apart from other speakers'.
struct SpeechSource {
  std::string session;           ///< "mic:line2", "api:127.0.0.1", a dashboard tab
  std::string actor;             ///< for notes and robot command logs
  std::optional<ZoneId> zone;    ///< the microphone's zone ("clean here")
  std::optional<RobotId> robot;  ///< the microphone's robot ("stop", "where are you")
};

struct SpeechOutcome {
  std::string reply;   ///< one or two sentences, to show and to speak
  std::string action;  ///< tasks_added, tasks_cancelled, answered, robot_command,
                       ///< confirm_needed, confirmed, dropped, none
  speech::Intent intent;
  std::vector<TaskRecord> tasks;  ///< added
  std::vector<TaskId> cancelled;
  std::vector<std::string> errors;  ///< what failed on the way (a zone, a robot)
};

class SpeechExecutor {
 public:
  /// @p cancel cancels one task the way the API does (store first, then the fleet).
  SpeechExecutor(Clock& clock, FleetControl& fleet, store::Store& store, TaskIntakePort& intake,
                 RobotControlPort& robots, std::function<Result<void>(TaskId)> cancel);

  SpeechOutcome handle(std::string_view text, const SpeechSource& source,
                       Duration default_deadline);

  void set_robot_control(RobotControlPort& robots) { robots_ = &robots; }

  static constexpr int32_t kSpeechPriority = 1;  ///< what a spoken task gets unless told

 private:
  SpeechOutcome clean(const speech::Intent& i, std::string_view text, const SpeechSource& s,
                      Duration default_deadline);
  SpeechOutcome cancel(const speech::Intent& i);
  SpeechOutcome control(const speech::Intent& i, const SpeechSource& s);
  SpeechOutcome run_control(const speech::Intent& i, const SpeechSource& s);
  SpeechOutcome answer(const speech::Intent& i);
  std::string zone_name(ZoneId id) const;

  struct Pending {
    speech::Intent intent;
    SteadyTime expires{};
  };

  Clock& clock_;
  FleetControl& fleet_;
  store::Store& store_;
  TaskIntakePort& intake_;
  RobotControlPort* robots_;
  std::function<Result<void>(TaskId)> cancel_;
  Duration confirm_timeout_ = std::chrono::seconds(30);
  std::map<std::string, Pending> pending_;  // per session
  std::vector<Zone> zones_;                 // of the sentence being handled
};

/// The answer to a query, in words, from what the fleet and the store know now.
std::string answer_query(const speech::Intent& intent, const std::vector<RobotView>& robots,
                         const std::vector<TaskRecord>& tasks, const std::vector<Zone>& zones,
                         const std::vector<store::AllergenAlert>& open_alerts);

}  // namespace roboclean::api
