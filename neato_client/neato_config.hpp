// Configuration of the Neato cloud backend. The daemon fills it from its config file and from
// systemd credentials; the secret fields are never logged.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agents/factory_map.hpp"
#include "agents/zone.hpp"
#include "base/time.hpp"
#include "base/version.hpp"

namespace roboclean::neato {

// "robocleand/<version>": what the Neato cloud sees in its logs.
inline std::string default_user_agent() {
  return "robocleand/" + std::string(version());
}

enum class AuthMode : uint8_t {
  Password,  // POST /sessions with email + password, then "Token token=..."
  Token,     // a pre-issued OAuth2 access token, sent as "Bearer ..."
};

// Which persistent-map boundary of which robot cleans a RoboClean zone.
struct ZoneBinding {
  ZoneId zone = 0;
  std::string serial;
  std::string map_id;       // persistent map id, e.g. "2019-04-15T15:21:37Z"
  std::string boundary_id;  // polygon boundary id on that map
  friend bool operator==(const ZoneBinding&, const ZoneBinding&) = default;
};

// Where a robot's charge base is on the factory map (for the paper's estimates).
struct RobotPlacement {
  std::string serial;
  size_t base_index = 0;  // 0-based index into FactoryMap::grid.bases()
};

// How often each robot's state is read when the config does not say (neato_client/README.md):
// once a minute per robot is what the Home Assistant integration does and what its maintainers
// call the intended rate; no rate limit was ever seen at it, and FHEM (85 s) and openHAB (at
// least 30 s) stay in the same range. Polls of different robots go to different robot URLs.
inline constexpr Duration kDefaultPollInterval{60'000};

struct RetryLimits {
  int32_t max_attempts = 3;  // per request, for transient faults (transport, 5xx, 429)
  Duration initial_backoff{500};
  Duration max_backoff{8000};
  int32_t not_found_before_refresh = 3;  // consecutive 404s before the robot list is re-read
  Duration login_cooldown{60'000};       // no new login attempt sooner than this after a failure
  // A Retry-After beyond this (the cloud asking for hours, or a garbage number) is cut to it.
  Duration max_retry_after{3'600'000};
};

struct Timeouts {
  Duration connect{10'000};
  Duration total{30'000};
  int64_t low_speed_bytes_per_second = 1;
  Duration low_speed_time{10'000};
  // A command that timed out once sent may still be on its way: the cloud can carry it out
  // after the client gave up. A state that shows it not carried out is read again this much
  // later before the command is called failed.
  Duration settle{5'000};
};

struct NeatoBackendConfig {
  std::string beehive_url = "https://beehive.neatocloud.com/";
  std::string nucleo_url;  // overrides every robot's nucleo_url when not empty
  std::string vendor = "neato";

  AuthMode auth = AuthMode::Password;
  std::string email;     // secret
  std::string password;  // secret
  std::string token;     // secret (AuthMode::Token)

  std::string ca_file;            // empty = the system CA store
  std::string pinned_public_key;  // CURLOPT_PINNEDPUBLICKEY: "sha256//...;sha256//..."; empty = off
  std::string user_agent = default_user_agent();

  Timeouts timeouts;
  RetryLimits retry;
  size_t worker_threads = 4;  // HTTP runs here, so one slow robot never stalls the others

  // Serials that become RobotId 1..N in this order; empty = the account's order.
  std::vector<std::string> robots;
  std::vector<ZoneBinding> zones;
  // When no binding exists, add a polygon for the zone's rectangle to the robot's first
  // persistent map (needs maps basic-2 and the factory map below).
  bool create_boundaries = false;

  // Optional: the factory map and each robot's base, for MoveTime (base -> zone only, as a real
  // robot cannot report its position) and for turning zone rectangles into boundaries.
  std::shared_ptr<const FactoryMap> factory_map;
  std::vector<RobotPlacement> placements;

  int32_t clean_mode = 2;       // startCleaning mode: 1 eco, 2 turbo
  int32_t navigation_mode = 1;  // 1 normal, 2 extra care, 3 deep
};

}  // namespace roboclean::neato
