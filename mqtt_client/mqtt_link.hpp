// The MQTT port: what the daemon needs of a broker connection, and nothing of libmosquitto.
// One real implementation (MosquittoLink) and, in the tests, the real broker behind it.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace roboclean::mqtt {

/// How a message may be treated when the broker is out of reach and the outbox is full.
enum class Delivery : uint8_t {
  State,  ///< the latest value of a topic: replaces an older one waiting; dropped first
  Event,  ///< something that happened: kept until the broker has it; a drop is counted and logged
};

struct OutMessage {
  std::string topic;
  std::string payload;
  Delivery kind = Delivery::State;
  bool retain = false;
  std::string correlation;  ///< MQTT 5 Correlation Data of a reply ("" for none)
};

struct InMessage {
  std::string topic;
  std::string payload;
  bool retained = false;       ///< replayed by the broker at subscribe time
  std::string response_topic;  ///< MQTT 5 Response Topic ("" for none)
  std::string correlation;     ///< MQTT 5 Correlation Data, echoed in the reply
};

/// What the link has done, for /metrics and the status.
struct LinkCounts {
  bool connected = false;
  uint64_t connects = 0;          ///< sessions that reached CONNACK success
  uint64_t connect_failures = 0;  ///< attempts refused or failed
  uint64_t published = 0;         ///< acknowledged by the broker (PUBACK)
  uint64_t refused = 0;           ///< PUBACK with an error reason (e.g. not authorised)
  uint64_t received = 0;
  uint64_t dropped_state = 0;   ///< older state values dropped from a full outbox
  uint64_t dropped_events = 0;  ///< events dropped from a full outbox (each one logged)
  size_t queued = 0;            ///< waiting in the outbox or unacknowledged
};

/// A broker connection that comes back by itself. Every call is safe from any thread.
class MqttLink {
 public:
  using MessageHandler = std::function<void(InMessage)>;
  using ConnectedHandler = std::function<void()>;
  virtual ~MqttLink() = default;
  /// Queues @p message (QoS 1); it is sent when the broker is connected.
  virtual void publish(OutMessage message) = 0;
  /// Subscribes @p filter (QoS 1) now and again after every reconnect.
  virtual void subscribe(const std::string& filter) = 0;
  virtual LinkCounts counts() const = 0;
};

}  // namespace roboclean::mqtt
