// What the speech executor (and later the API) needs to command one robot. The service wires it
// to the fleet's robot commands; until those exist, UnavailableRobotControl says so plainly.
#pragma once

#include <cstdint>
#include <string_view>

#include "base/result.hpp"

namespace roboclean::api {

/// Commands one robot.
class RobotControlPort {
 public:
  virtual ~RobotControlPort() = default;
  /// @p command is "pause", "resume", "stop" or "send_to_base"; @p actor says who gave it (for
  /// the log). @returns Errc::NotFound for an unknown robot, Errc::Rejected when the robot
  /// refuses, Errc::Unsupported when the backend cannot.
  virtual Result<void> command(int64_t robot, std::string_view command, std::string_view actor) = 0;
};

/// The port before robot commands are wired: every command fails with Errc::Unsupported.
class UnavailableRobotControl final : public RobotControlPort {
 public:
  Result<void> command(int64_t robot, std::string_view command, std::string_view actor) override;
};

}  // namespace roboclean::api
