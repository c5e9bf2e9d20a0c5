// robocleand's configuration as plain values, validated once by load_config() (config_load.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "agents/factory_map.hpp"
#include "agents/task.hpp"
#include "agents/time.hpp"
#include "agents/zone.hpp"
#include "daemon/allergen_sensor_config.hpp"
#include "daemon/config/endpoint.hpp"
#include "neato_client/neato_config.hpp"
#include "simulator_backend/sim_config.hpp"

namespace roboclean::config {

inline constexpr int64_t kConfigVersion = 1;
inline constexpr const char* kDefaultConfigPath = "/etc/roboclean/roboclean.toml";

// A secret read from $CREDENTIALS_DIRECTORY or a private file. Never printed.
class Secret {
 public:
  Secret() = default;
  explicit Secret(std::string value) : value_(std::move(value)) {}
  const std::string& reveal() const { return value_; }
  bool empty() const { return value_.empty(); }

 private:
  std::string value_;
};

// Where a secret comes from: exactly one of the two is set.
struct SecretRef {
  std::string credential;  // name under $CREDENTIALS_DIRECTORY (systemd LoadCredential=)
  std::string file;        // a file not readable by group or others
  std::string describe() const;
};

// Random ad hoc tasks, as the paper's prototype made up speech requests (simulator only).
struct AdhocGenerator {
  bool enabled = false;
  Duration mean_interval{600'000};
  uint64_t seed = 1;
  int32_t priority = 3;
  Duration deadline{3'600'000};  // after the task is made
};

// Powder on the simulated floor at start, e.g. peanut flour for the emulated NIR sensors to find.
struct SimulatedSpill {
  std::string material;
  Rect rect;
  double units = 5.0;  // dust units per cell
};

struct SimulatorSettings {
  std::string map_path;
  sim::SimulatorConfig rates;
  std::optional<Duration> step_period;  // default: the map's STEP_MS
  AdhocGenerator adhoc;
  std::vector<SimulatedSpill> spills;
};

// The Neato cloud; make_backend (daemon/service/wiring.cpp) turns it into a NeatoBackendConfig.
struct NeatoSettings {
  std::string beehive_url = "https://beehive.neatocloud.com/";
  std::string nucleo_url;  // empty: each robot's own nucleo_url
  std::string vendor = "neato";
  enum class Auth : uint8_t { Password, Token } auth = Auth::Password;
  std::string email;
  SecretRef password_ref;
  SecretRef token_ref;
  Secret password;  // resolved from password_ref
  Secret token;     // resolved from token_ref
  std::string ca_file;
  std::string pinned_public_key;
  std::vector<std::string> robots;  // serials, become robots 1..N
  std::vector<neato::ZoneBinding> zones;
  bool create_boundaries = false;
};

enum class BackendKind : uint8_t { Simulator, Neato };

struct ScheduleEntry {
  std::string zone;              // id, name or alias; resolved against the zones at run time
  std::vector<int32_t> minutes;  // times of day, minutes after local midnight
  Duration deadline{7'200'000};  // after the start time
  int32_t priority = 2;
};

struct ApiSettings {
  std::vector<Endpoint> listen{Endpoint::tcp("127.0.0.1", 8377)};  // port 0 = any free port
  std::string socket;                                              // Unix socket path; empty = none
  std::string token_file;                                          // default <state_dir>/api-token
  std::string static_dir;  // the web dashboard's files, served at /; empty = no dashboard
};

struct LogSettings {
  std::string level = "info";
  std::map<std::string, std::string> components;  // component -> level
};

struct DaemonConfig {
  std::vector<std::string> files;  // the files read, in order
  BackendKind backend = BackendKind::Simulator;
  SimulatorSettings simulator;
  NeatoSettings neato;

  // The factory: the simulator's map, or for real robots the map used for estimates.
  std::string factory_map_path;
  std::shared_ptr<const FactoryMap> factory_map;
  std::vector<Zone> zones;  // inline zones and the zones file, checked against the map

  std::string strategy = "paper";
  Duration poll_interval{1'000};
  Duration bid_timeout{2'000};
  uint64_t seed = 1;
  Duration default_deadline{3'600'000};  // for API tasks that give none

  std::vector<ScheduleEntry> schedule;
  std::vector<daemon::AllergenSensorConfig> sensors;
  ApiSettings api;
  std::string state_dir;
  std::string logs_dir;
  LogSettings log;
  bool send_robots_home_on_stop = false;
};

const char* to_string(BackendKind kind);

}  // namespace roboclean::config
