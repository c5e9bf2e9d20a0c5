// What the speech executor needs to command one robot, and its one implementation on the fleet.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "agents/fleet.hpp"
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

/// The fleet's robot commands for a caller that cannot wait for the robot's answer (a spoken
/// command is answered at once): the command is checked and sent; @p outcome hears how it went
/// (on the executor), for the log and the event log.
class FleetRobotControl final : public RobotControlPort {
 public:
  using Outcome = std::function<void(RobotId robot, RobotCommand command, const std::string& actor,
                                     const Result<void>& result)>;
  FleetRobotControl(FleetControl& fleet, Outcome outcome)
      : fleet_(fleet), outcome_(std::move(outcome)) {}
  Result<void> command(int64_t robot, std::string_view command, std::string_view actor) override;

 private:
  FleetControl& fleet_;
  Outcome outcome_;
};

}  // namespace roboclean::api
