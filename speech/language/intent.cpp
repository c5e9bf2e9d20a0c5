#include "speech/language/intent.hpp"

#include <fmt/format.h>

namespace roboclean::speech {

const char* to_string(IntentKind kind) {
  switch (kind) {
    case IntentKind::Clean:
      return "clean";
    case IntentKind::Negated:
      return "negated";
    case IntentKind::Cancel:
      return "cancel";
    case IntentKind::Query:
      return "query";
    case IntentKind::Control:
      return "control";
    case IntentKind::Confirm:
      return "confirm";
    case IntentKind::Deny:
      return "deny";
    case IntentKind::Help:
      return "help";
    case IntentKind::NotUnderstood:
      return "not_understood";
  }
  return "?";
}

const char* to_string(QueryKind kind) {
  switch (kind) {
    case QueryKind::Where:
      return "where";
    case QueryKind::Doing:
      return "doing";
    case QueryKind::Battery:
      return "battery";
    case QueryKind::Remaining:
      return "remaining";
    case QueryKind::Alerts:
      return "alerts";
    case QueryKind::Team:
      return "team";
  }
  return "?";
}

const char* to_string(ControlKind kind) {
  switch (kind) {
    case ControlKind::Pause:
      return "pause";
    case ControlKind::Resume:
      return "resume";
    case ControlKind::Stop:
      return "stop";
    case ControlKind::SendHome:
      return "send_to_base";
  }
  return "?";
}

std::string describe(const Intent& i) {
  std::string out = to_string(i.kind);
  if (i.kind == IntentKind::Query) out += fmt::format(" {}", to_string(i.query));
  if (i.kind == IntentKind::Control) out += fmt::format(" {}", to_string(i.control));
  if (!i.zones.empty()) out += fmt::format(" zones={}", fmt::join(i.zones, ","));
  if (i.task) out += fmt::format(" task={}", *i.task);
  if (i.priority) out += fmt::format(" priority={}", *i.priority);
  if (i.deadline) {
    out += fmt::format(
        " deadline={}",
        std::chrono::duration_cast<std::chrono::seconds>(i.deadline->time_since_epoch()).count());
  }
  if (i.robot) out += fmt::format(" robot={}", *i.robot);
  if (i.team) out += " team";
  return out;
}

}  // namespace roboclean::speech
