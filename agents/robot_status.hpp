// What a robot reports about itself, in the terms of the Neato state JSON (neato-api.md §5).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "agents/task.hpp"
#include "agents/zone.hpp"

namespace roboclean {

enum class RobotState : uint8_t { Invalid = 0, Idle = 1, Busy = 2, Paused = 3, Error = 4 };

enum class RobotAction : uint8_t {
  None = 0,
  HouseCleaning = 1,
  SpotCleaning = 2,
  ManualCleaning = 3,
  Docking = 4,
  UserMenuActive = 5,
  SuspendedCleaning = 6,
  Updating = 7,
  CopyingLogs = 8,
  RecoveringLocation = 9,
  IecTest = 10,
  MapCleaning = 11,
  ExploringMap = 12,
  AcquiringMapIds = 13,
  CreatingMap = 14,
  SuspendedExploration = 15,
};

// Neato alert and error codes the agents act on (neato-api.md §5.4, §5.5).
inline constexpr const char* kAlertRunCompleted = "clean_completed_to_start";
inline constexpr const char* kAlertRunIncomplete = "clean_incomplete_to_start";
inline constexpr const char* kAlertBinFull = "dustbin_full";
inline constexpr const char* kErrorBinFull = "ui_error_dust_bin_full";

struct AvailableCommands {
  bool start = false;
  bool stop = false;
  bool pause = false;
  bool resume = false;
  bool go_to_base = false;
};

struct RobotStatus {
  RobotState state = RobotState::Invalid;
  RobotAction action = RobotAction::None;
  int32_t charge = 0;  // percent
  bool docked = false;
  bool charging = false;
  std::string error;  // Neato error code, empty when none
  std::string alert;  // Neato alert code, empty when none
  AvailableCommands commands;
  std::optional<ZoneId> zone;  // the zone being cleaned, when the backend knows it
  // Cells of the current run's sweep done (counted from the zone's first), when the backend knows.
  std::optional<int32_t> swept;
};

struct RobotInfo {
  RobotId id = 0;
  std::string name;
  std::string model;
};

const char* to_string(RobotState state);
const char* to_string(RobotAction action);
// True when a robot in this state can take new work now or after finishing its current run.
bool is_serviceable(const RobotStatus& status);
// Busy with a clean (house, map, spot, or suspended to recharge mid-run).
bool is_cleaning(const RobotStatus& status);
// In the middle of a run: cleaning, or paused in it (a paused robot resumes where it stopped).
bool is_in_a_run(const RobotStatus& status);
// What a robot that reports its own state and not its commands can be asked, from that state.
AvailableCommands commands_for(const RobotStatus& status);

}  // namespace roboclean
