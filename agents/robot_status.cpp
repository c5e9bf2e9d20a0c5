#include "agents/robot_status.hpp"

#include <array>

namespace roboclean {

const char* to_string(RobotState state) {
  static constexpr std::array<const char*, 5> kNames = {"invalid", "idle", "busy", "paused",
                                                        "error"};
  return size_t(state) < kNames.size() ? kNames[size_t(state)] : "invalid";
}

const char* to_string(RobotAction action) {
  static constexpr std::array<const char*, 16> kNames = {
      "none",          "house cleaning",      "spot cleaning",      "manual cleaning",
      "docking",       "user menu active",    "suspended cleaning", "updating",
      "copying logs",  "recovering location", "IEC test",           "map cleaning",
      "exploring map", "acquiring map ids",   "creating map",       "suspended exploration"};
  return size_t(action) < kNames.size() ? kNames[size_t(action)] : "invalid";
}

bool is_serviceable(const RobotStatus& status) {
  return status.state == RobotState::Idle || status.state == RobotState::Busy ||
         status.state == RobotState::Paused;
}

bool is_cleaning(const RobotStatus& s) {
  return s.state == RobotState::Busy &&
         (s.action == RobotAction::MapCleaning || s.action == RobotAction::HouseCleaning ||
          s.action == RobotAction::SpotCleaning || s.action == RobotAction::SuspendedCleaning);
}

AvailableCommands commands_for(const RobotStatus& s) {
  const bool moving = s.state == RobotState::Busy;
  AvailableCommands c;
  c.start = s.state == RobotState::Idle;
  c.stop = moving || s.state == RobotState::Paused;
  c.pause = moving;
  c.resume = s.state == RobotState::Paused;
  c.go_to_base = !s.docked && s.state != RobotState::Error;
  return c;
}

bool is_in_a_run(const RobotStatus& s) {
  return is_cleaning(s) || s.state == RobotState::Paused;
}

}  // namespace roboclean
