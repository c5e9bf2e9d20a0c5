// Nucleo, the signed robot-message relay (neato-api.md §3): one POST per command.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "base/result.hpp"
#include "neato_client/beehive_client.hpp"
#include "neato_client/http_transport.hpp"
#include "neato_client/neato_config.hpp"
#include "neato_client/retry.hpp"

namespace roboclean::neato {

inline constexpr std::string_view kCouldNotFindRobot =
    "Could not find robot_serial for specified vendor_name";

// The signed request for one command (exposed for tests and the recorder).
HttpRequest nucleo_request(const NeatoRobot& robot, std::string_view vendor, std::string_view body,
                           std::string_view date);

// The command envelope: {"reqId":"1","cmd":...,"params":...}; params omitted when null.
std::string nucleo_body(std::string_view cmd, const nlohmann::json& params);

/// Thread-safe (stateless apart from the transport).
class NucleoClient {
 public:
  NucleoClient(const NeatoBackendConfig& config, HttpTransport& transport, Environment& env);

  /// Sends @p cmd and returns the reply object when its result is "ok".
  /// Errors: Offline (404 "could not find robot"), NotOnBase (not_on_charge_base), Rejected
  /// (command_rejected, not_idle), Unsupported (command_not_found), Protocol (anything malformed),
  /// Transport/Timeout (after the retries).
  /// A Command is sent again only when it provably never arrived (or got 429). When it fails in a
  /// way that leaves open whether the robot ran it (no reply, 5xx, an unreadable reply),
  /// @p ambiguous (if given) is set: the caller must read the robot's state to know.
  Result<nlohmann::json> send(const NeatoRobot& robot, std::string_view cmd,
                              const nlohmann::json& params = nullptr,
                              Idempotency idempotency = Idempotency::Idempotent,
                              bool* ambiguous = nullptr);

 private:
  const NeatoBackendConfig& config_;
  HttpTransport& transport_;
  Environment& env_;
  HoldOff hold_off_;  // per robot: Retry-After from Nucleo
};

}  // namespace roboclean::neato
