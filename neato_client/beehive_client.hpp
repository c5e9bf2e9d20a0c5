// Beehive, the account API (neato-api.md §2): login, the robot list and persistent maps.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "neato_client/http_transport.hpp"
#include "neato_client/neato_config.hpp"
#include "neato_client/retry.hpp"

namespace roboclean::neato {

struct NeatoRobot {
  std::string serial;
  std::string name;
  std::string model;
  std::string secret_key;  // secret: signs Nucleo messages
  std::string nucleo_url;
  std::vector<std::string> traits;
};

struct PersistentMap {
  std::string id;
  std::string name;
};

/// Thread-safe. A password session is opened on first use and re-opened once when Beehive
/// answers 401/403; after a failed login no new attempt is made for retry.login_cooldown.
class BeehiveClient {
 public:
  BeehiveClient(const NeatoBackendConfig& config, HttpTransport& transport, Environment& env);

  Result<std::vector<NeatoRobot>> robots();
  Result<std::vector<PersistentMap>> persistent_maps(const std::string& serial);
  uint64_t login_count() const;

 private:
  Result<HttpResponse> get(const std::string& path);
  // The Authorization header value, logging in first when there is no session.
  Result<std::string> authorization(uint64_t& generation);
  void drop_session(uint64_t generation);
  Result<void> login_locked();

  const NeatoBackendConfig& config_;
  HttpTransport& transport_;
  Environment& env_;
  mutable std::mutex mutex_;  // held across a login, so concurrent callers wait for it
  std::string session_;       // secret
  uint64_t generation_ = 0;
  uint64_t logins_ = 0;
  std::optional<SteadyTime> failed_at_;
  Error login_error_;
  HoldOff hold_off_;  // Retry-After from Beehive
};

// Joins a base URL and a relative path with exactly one '/'.
std::string join_url(std::string_view base, std::string_view path);

}  // namespace roboclean::neato
