// What a message from the broker asks for, decided from its topic and payload alone. Pure, and
// the libFuzzer target's subject (tests/fuzz/mqtt_inbound_fuzz.cpp): any bytes give an answer.
#pragma once

#include <cstdint>
#include <string>

#include "daemon/mqtt/topics.hpp"
#include "mqtt_client/mqtt_link.hpp"

namespace roboclean::mqtt_bridge {

inline constexpr size_t kMaxPayload = 64 * 1024;

struct Inbound {
  enum class Kind : uint8_t {
    Ignore,            ///< not for us (our own state echoed back, a foreign topic)
    Invalid,           ///< for us, but malformed: `error` says why
    HaStatus,          ///< Home Assistant's birth or will; `online`
    RetainedConfig,    ///< a retained discovery config with our unique-id prefix; `object_id`
    RobotCommand,      ///< `id` = robot; `body` is the control API's command body
    RobotStart,        ///< HA's "start": resume a paused robot, or return it to service
    TaskRequest,       ///< `body` is the control API's task body
    AlertAcknowledge,  ///< `id` = alert; `body` the acknowledgement's
  };
  Kind kind = Kind::Ignore;
  std::string error;
  int64_t id = 0;
  std::string body;         ///< JSON, valid UTF-8, without our own "reply_to" key
  std::string reply_to;     ///< Response Topic or the payload's "reply_to"; checked
  std::string correlation;  ///< MQTT 5 Correlation Data, echoed in the reply
  std::string client;       ///< for the record: "mqtt:homeassistant" or "mqtt"
  bool online = false;
  std::string component;  ///< RetainedConfig: the platform of its topic
  std::string object_id;
};

Inbound parse_inbound(const Topics& topics, const mqtt::InMessage& message);

}  // namespace roboclean::mqtt_bridge
