// The Neato account as RoboClean uses it: robots numbered 1..N, their state, commands and zone
// cleaning. Blocking and thread-safe; NeatoBackend runs it on worker threads.
#pragma once

#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "agents/robot_status.hpp"
#include "neato_client/beehive_client.hpp"
#include "neato_client/clean_params.hpp"
#include "neato_client/nucleo_client.hpp"
#include "neato_client/state_parser.hpp"

namespace roboclean::neato {

// How commands whose reply was lost were settled (for figures and tests).
struct CommandStats {
  uint64_t commands = 0;                // state-changing commands sent
  uint64_t ambiguous = 0;               // no usable reply: the robot's state was read to decide
  uint64_t reconciled_applied = 0;      // ... and it showed the command had been carried out
  uint64_t reconciled_not_applied = 0;  // ... and it showed it had not
  uint64_t unresolved = 0;              // ... and the state could not be read either
};

// What a robot's state says about a command whose reply was lost.
enum class Verdict : uint8_t { Applied, NotApplied, Unknown };
// @p boundary_id: for a zone clean, the boundary it was sent for ("" for a house clean).
Verdict command_verdict(std::string_view cmd, const NeatoState& state,
                        std::string_view boundary_id = {});

class NeatoClient {
 public:
  NeatoClient(NeatoBackendConfig config, HttpTransport& transport, Environment env);

  /// Reads the robot list (again) and numbers the robots; returns them in RobotId order.
  Result<std::vector<RobotInfo>> discover();
  Result<NeatoState> state(RobotId robot);
  /// startCleaning (whole floor), stopCleaning, pauseCleaning, resumeCleaning, sendToBase.
  Result<NeatoState> command(RobotId robot, std::string_view cmd);
  Result<void> find_me(RobotId robot);
  Result<void> dismiss_current_alert(RobotId robot);
  Result<nlohmann::json> get_map_boundaries(RobotId robot, const std::string& map_id);
  Result<nlohmann::json> set_map_boundaries(RobotId robot, const std::string& map_id,
                                            const nlohmann::json& boundaries);
  Result<std::vector<PersistentMap>> persistent_maps(RobotId robot);
  /// Cleans @p zone through its boundary (configured, or created when allowed).
  Result<NeatoState> clean_zone(RobotId robot, const Zone& zone);

  /// Brings the robot's boundary for @p zone in line with its rectangle (and its name, for a
  /// boundary RoboClean made): after a zone changed at run time. Nothing to do (no boundary of
  /// that zone on the robot) is false; a failure is kept, and the next clean of the zone on
  /// that robot updates the boundary first (zone_boundaries.cpp).
  Result<bool> update_zone(RobotId robot, const Zone& zone);

  /// The RoboClean zone a robot reports cleaning, from its boundary id.
  std::optional<ZoneId> zone_of(RobotId robot, const std::string& boundary_id) const;
  std::optional<std::string> serial(RobotId robot) const;
  const NeatoBackendConfig& config() const { return config_; }
  uint64_t list_fetches() const;
  uint64_t login_count() const { return beehive_.login_count(); }
  CommandStats command_stats() const;

 private:
  Result<NeatoRobot> robot(RobotId id);
  Result<std::vector<RobotInfo>> refresh_locked();
  // Sends a command and keeps the 404 count that triggers a fresh robot list.
  Result<nlohmann::json> message(RobotId id, std::string_view cmd,
                                 const nlohmann::json& params = nullptr,
                                 Idempotency idempotency = Idempotency::Idempotent,
                                 bool* ambiguous = nullptr);
  // Sends a state-changing command; when its fate is unclear, reads the state to settle it.
  Result<NeatoState> run_command(RobotId id, std::string_view cmd, const nlohmann::json& params,
                                 std::string_view boundary_id);
  Result<NeatoState> state_reply(RobotId id, const nlohmann::json& reply);
  Result<ZoneBinding> binding(RobotId id, const NeatoRobot& robot, const Zone& zone);
  Result<ZoneBinding> create_boundary(RobotId id, const NeatoRobot& robot, const Zone& zone);
  Result<bool> update_boundary(RobotId id, const NeatoRobot& robot, const Zone& zone);
  Services services(RobotId id);

  NeatoBackendConfig config_;
  Environment env_;
  BeehiveClient beehive_;
  NucleoClient nucleo_;

  std::mutex list_mutex_;  // one robot-list fetch at a time
  mutable std::mutex mutex_;
  std::vector<std::string> order_;  // RobotId - 1 -> serial
  std::map<std::string, NeatoRobot> robots_;
  std::map<std::string, int32_t> not_found_;
  std::map<std::string, Services> services_;
  std::vector<ZoneBinding> bindings_;
  std::set<std::pair<std::string, ZoneId>> stale_boundaries_;  // serial, zone: update failed
  bool listed_ = false;
  bool stale_ = false;
  uint64_t list_fetches_ = 0;
  CommandStats stats_;
};

}  // namespace roboclean::neato
