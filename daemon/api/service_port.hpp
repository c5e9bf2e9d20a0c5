// What the control API needs of the service, and nothing more: the API includes no service
// header; the service implements these ports and hands them to the Controller.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "agents/fleet.hpp"
#include "base/result.hpp"
#include "base/time.hpp"

namespace roboclean::api {

/// The durable way into the fleet: a task is stored before the caller hears "yes".
class TaskIntakePort {
 public:
  virtual ~TaskIntakePort() = default;
  /// Submits and stores @p request; @p client (the API client that asked, "" for none) goes
  /// into the hygiene record with the zone as it is now.
  /// @returns Errc::NotFound for an unknown zone, Errc::Io when the store fails.
  virtual Result<TaskRecord> submit(TaskRequest request, const std::string& client = {}) = 0;
};

/// One NIR sensor as /api/v1/sensors shows it.
struct SensorStatus {
  std::string name;
  std::string link;  ///< "tty /dev/pts/3"
  uint64_t scans = 0;
  uint64_t references = 0;
  uint64_t rejected = 0;
  uint64_t unknown = 0;
  uint64_t positives = 0;
  uint64_t errors = 0;
  uint64_t hits = 0;
  std::map<std::string, uint64_t> labels;  ///< scans by classified label
  int64_t warm_up_ms = 0;                  ///< the configured lamp warm-up
  bool warming_up = false;                 ///< the lamp is warming up: no scans yet
  int64_t warm_up_remaining_ms = 0;
  uint64_t white_refused = 0;       ///< white references refused by the white check
  uint64_t drift_rereferences = 0;  ///< drift checks that asked for new references
};

/// What the voice front end heard, as /api/v1/status and /metrics show it.
struct VoiceCounts {
  uint64_t utterances = 0;   ///< cut from the microphones' audio
  uint64_t woken = 0;        ///< began with the wake phrase
  uint64_t asked_again = 0;  ///< too unsure to act: "Sorry, say that again."
  uint64_t carried_out = 0;  ///< sentences handed to the command language
  uint64_t failures = 0;     ///< a microphone's thread threw (and was restarted)
};

/// The MQTT link, as /api/v1/status and /metrics show it.
struct MqttCounts {
  bool connected = false;
  uint64_t connects = 0;          ///< sessions the broker accepted
  uint64_t connect_failures = 0;  ///< attempts refused or failed
  uint64_t published = 0;         ///< messages the broker acknowledged
  uint64_t refused = 0;           ///< messages the broker or the library refused
  uint64_t received = 0;
  uint64_t dropped_state = 0;   ///< older state values dropped from a full outbox
  uint64_t dropped_events = 0;  ///< events dropped from a full outbox
  uint64_t queued = 0;          ///< waiting for the broker now
};

}  // namespace roboclean::api
