// robocleand's configuration as plain values, validated once by load_config() (config_load.hpp).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "agents/bid_strategy.hpp"
#include "agents/factory_map.hpp"
#include "agents/task.hpp"
#include "agents/zone.hpp"
#include "base/time.hpp"
#include "daemon/api/api_settings.hpp"
#include "mqtt_client/link_options.hpp"
#include "neato_client/neato_config.hpp"
#include "nir_sensor/station/sensor_config.hpp"
#include "simulator_backend/sim_config.hpp"
#include "valetudo_client/calibration.hpp"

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
  friend bool operator==(const Secret&, const Secret&) = default;

 private:
  std::string value_;
};

// Where a secret comes from: exactly one of the two is set.
struct SecretRef {
  std::string credential;  // name under $CREDENTIALS_DIRECTORY (systemd LoadCredential=)
  std::string file;        // a file not readable by group or others
  std::string describe() const;
  friend bool operator==(const SecretRef&, const SecretRef&) = default;
};

// Random ad hoc tasks, as the paper's prototype made up speech requests (simulator only).
struct AdhocGenerator {
  bool enabled = false;
  Duration mean_interval{600'000};
  uint64_t seed = 1;
  int32_t priority = 3;
  Duration deadline{3'600'000};  // after the task is made
  friend bool operator==(const AdhocGenerator&, const AdhocGenerator&) = default;
};

// Powder on the simulated floor at start, e.g. peanut flour for the emulated NIR sensors to find.
struct SimulatedSpill {
  std::string material;
  Rect rect;
  double units = 5.0;  // dust units per cell
  friend bool operator==(const SimulatedSpill&, const SimulatedSpill&) = default;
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
  // Field by field, so a new field is compared on reload without anyone remembering to.
  friend bool operator==(const NeatoSettings&, const NeatoSettings&) = default;
};

// Valetudo robots on the plant LAN; make_backend turns it into a ValetudoBackendConfig.
struct ValetudoRobotSettings {
  std::string url;
  std::string username;
  SecretRef password_ref;
  Secret password;  // resolved from password_ref
  std::vector<valetudo::CalibrationPoint> calibration;
  std::string map_id;  // the robot's map when it was calibrated; "" = the first one seen
  friend bool operator==(const ValetudoRobotSettings&, const ValetudoRobotSettings&) = default;
};

struct ValetudoSettings {
  std::vector<ValetudoRobotSettings> robots;  // robot i is the i-th base on factory.map
  Duration pose_interval{5'000};  // the map (the robot's position) is read at most this often
  bool follow_state = true;       // follow each robot's state-attribute stream (SSE)
  friend bool operator==(const ValetudoSettings&, const ValetudoSettings&) = default;
};

// Botvacs on their serial consoles, driven by our own navigation (docs/neato-serial.md).
struct NeatoSerialRobotSettings {
  std::string device;         // a tty path or usb:VID[:PID]
  std::optional<Cell> start;  // its base cell; default: robot i is the i-th base on factory.map
  friend bool operator==(const NeatoSerialRobotSettings&,
                         const NeatoSerialRobotSettings&) = default;
};

struct NeatoSerialSettings {
  std::vector<NeatoSerialRobotSettings> robots;
  Duration watchdog{10'000};  // no status read by its agent this long: the wheels are disabled
  friend bool operator==(const NeatoSerialSettings&, const NeatoSerialSettings&) = default;
};

enum class BackendKind : uint8_t { Simulator, Neato, Valetudo, NeatoSerial };

struct ScheduleEntry {
  std::string zone;              // id, name or alias; resolved against the zones at run time
  std::vector<int32_t> minutes;  // times of day, minutes after local midnight
  Duration deadline{7'200'000};  // after the start time
  int32_t priority = 2;
  friend bool operator==(const ScheduleEntry&, const ScheduleEntry&) = default;
};

// [speech] and its [[speech.microphone]] entries: the voice front end (speech/voice). Present
// means enabled; the service turns these into speech::VoiceSettings.
struct SpeechMicrophone {
  std::string id;
  std::string device;  // ALSA capture device (from "alsa:NAME"), or
  std::string file;    // a file or FIFO of 16 kHz 16-bit mono PCM
  std::optional<ZoneId> zone;
  std::optional<RobotId> robot;
  friend bool operator==(const SpeechMicrophone&, const SpeechMicrophone&) = default;
};

struct SpeechSettings {
  bool enabled = false;
  std::string wake_phrase = "robo clean";
  double wake_threshold = 1e-40;         // the keyword search's; lower wakes more eagerly
  double confidence = 0.07;              // below it the front end asks again (speech/README.md)
  std::string adaptation;                // an MLLR transform to the site's speakers; empty: none
  std::string voice = "en-us";           // espeak-ng voice of the replies
  std::string reply_device = "default";  // ALSA playback ("alsa:NAME"); empty: "none"
  std::string reply_file;                // or each reply as a WAV file
  std::string reply_text_file;           // and/or its text appended as a line
  std::vector<SpeechMicrophone> microphones;
  friend bool operator==(const SpeechSettings&, const SpeechSettings&) = default;
};

// [mqtt]: the plant's broker (docs/mqtt.md). Absent: no MQTT.
struct MqttSettings {
  bool enabled = false;
  std::string broker_url;
  mqtt::BrokerAddress broker;  // parsed from broker_url
  std::string client_id = "robocleand";
  std::string username;
  SecretRef password_ref;
  Secret password;  // resolved from password_ref
  std::string ca_file, cert_file, key_file;
  std::string topic_prefix = "roboclean";
  std::string discovery_prefix = "homeassistant";  // "" turns Home Assistant discovery off
  Duration keepalive{30'000};
  bool allow_plaintext = false;  // mqtt:// to a broker beyond loopback
  friend bool operator==(const MqttSettings&, const MqttSettings&) = default;
};

using ApiSettings = api::ApiSettings;

struct LogSettings {
  std::string level = "info";
  std::map<std::string, std::string> components;  // component -> level
};

struct DaemonConfig {
  std::vector<std::string> files;  // the files read, in order
  BackendKind backend = BackendKind::Simulator;
  SimulatorSettings simulator;
  NeatoSettings neato;
  ValetudoSettings valetudo;
  NeatoSerialSettings neato_serial;

  // The factory: the simulator's map, or for real robots the map used for estimates.
  std::string factory_map_path;
  std::shared_ptr<const FactoryMap> factory_map;
  std::vector<Zone> zones;  // inline zones and the zones file, checked against the map

  std::string strategy = kDefaultStrategy;
  Duration poll_interval{1'000};
  Duration bid_timeout{2'000};
  PreemptPolicy preempt;  // preempt, preempt_priority, max_suspensions
  uint64_t seed = 1;
  Duration default_deadline{3'600'000};  // for API tasks that give none

  std::vector<ScheduleEntry> schedule;
  std::vector<nir::AllergenSensorConfig> sensors;
  SpeechSettings speech;
  ApiSettings api;
  MqttSettings mqtt;
  std::string state_dir;
  // [store] retention: finished tasks older than this leave the database. Two years by default:
  // cleaning records are food-safety records, and FDA's preventive-controls rule (21 CFR 117.315)
  // keeps those at least two years; audits (BRCGS, IFS) look back a year or more.
  Duration store_retention{730LL * 86'400'000};
  std::string logs_dir;
  LogSettings log;
  bool send_robots_home_on_stop = false;
};

const char* to_string(BackendKind kind);

}  // namespace roboclean::config
