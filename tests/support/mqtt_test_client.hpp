// A plain MQTT 5 client for tests, on libmosquitto's own loop thread (not RoboClean's link): it
// records every message it receives and publishes with or without a response topic.
#pragma once

#include <mosquitto.h>
#include <mqtt_protocol.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/eventually.hpp"

namespace roboclean::testing {

struct ReceivedMessage {
  std::string topic;
  std::string payload;
  bool retained = false;
  std::string correlation;
};

class MqttTestClient {
 public:
  // clean = false: a persistent session (Session Expiry "never"), kept by the broker across its
  // restart with persistence on.
  MqttTestClient(const std::string& id, const std::string& user, const std::string& password,
                 int port, bool clean = true)
      : port_(port), clean_(clean) {
    mosquitto_lib_init();
    m_ = mosquitto_new(id.c_str(), clean, this);
    mosquitto_int_option(m_, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
    mosquitto_username_pw_set(m_, user.c_str(), password.c_str());
    mosquitto_message_v5_callback_set(m_, &MqttTestClient::on_message);
    mosquitto_connect_v5_callback_set(m_, &MqttTestClient::on_connect);
    mosquitto_reconnect_delay_set(m_, 1, 1, false);
  }
  ~MqttTestClient() {
    mosquitto_disconnect(m_);
    mosquitto_loop_stop(m_, false);  // not force: a cancelled thread would keep its locks
    mosquitto_destroy(m_);
  }

  // Connects (and reconnects by itself); true once the broker has accepted.
  bool connect() {
    mosquitto_property* props = nullptr;
    if (!clean_) mosquitto_property_add_int32(&props, MQTT_PROP_SESSION_EXPIRY_INTERVAL, 3600);
    int rc = mosquitto_connect_bind_v5(m_, "127.0.0.1", port_, 5, nullptr, props);
    mosquitto_property_free_all(&props);
    if (rc != MOSQ_ERR_SUCCESS) return false;
    mosquitto_loop_start(m_);
    return eventually([&] { return connected(); }, std::chrono::seconds(5));
  }
  bool connected() {
    std::lock_guard lock(mutex_);
    return connack_ == 0;
  }
  int connack() {
    std::lock_guard lock(mutex_);
    return connack_;
  }
  void subscribe(const std::string& filter) {
    {
      std::lock_guard lock(mutex_);
      filters_.push_back(filter);
    }
    mosquitto_subscribe_v5(m_, nullptr, filter.c_str(), 1, 0, nullptr);
  }
  void publish(const std::string& topic, const std::string& payload, bool retain = false,
               const std::string& response_topic = "", const std::string& correlation = "") {
    mosquitto_property* props = nullptr;
    if (!response_topic.empty())
      mosquitto_property_add_string(&props, MQTT_PROP_RESPONSE_TOPIC, response_topic.c_str());
    if (!correlation.empty()) {
      mosquitto_property_add_binary(&props, MQTT_PROP_CORRELATION_DATA, correlation.data(),
                                    uint16_t(correlation.size()));
    }
    mosquitto_publish_v5(m_, nullptr, topic.c_str(), int(payload.size()), payload.data(), 1, retain,
                         props);
    mosquitto_property_free_all(&props);
  }

  std::vector<ReceivedMessage> messages() {
    std::lock_guard lock(mutex_);
    return messages_;
  }
  // The last message on @p topic that satisfies @p ok, waiting up to @p timeout (scaled).
  std::optional<ReceivedMessage> wait_for(
      const std::string& topic, std::function<bool(const ReceivedMessage&)> ok,
      std::chrono::milliseconds timeout = std::chrono::milliseconds(10'000)) {
    std::optional<ReceivedMessage> found;
    eventually(
        [&] {
          for (const auto& m : messages()) {
            if (m.topic == topic && ok(m)) found = m;
          }
          return found.has_value();
        },
        timeout);
    return found;
  }
  size_t count(const std::function<bool(const ReceivedMessage&)>& ok) {
    size_t n = 0;
    for (const auto& m : messages())
      n += ok(m) ? 1 : 0;
    return n;
  }
  void clear() {
    std::lock_guard lock(mutex_);
    messages_.clear();
  }

 private:
  static void on_connect(mosquitto* m, void* self_ptr, int rc, int, const mosquitto_property*) {
    auto* self = static_cast<MqttTestClient*>(self_ptr);
    std::vector<std::string> filters;
    {
      std::lock_guard lock(self->mutex_);
      self->connack_ = rc;
      filters = self->filters_;
    }
    if (rc == 0) {
      for (const auto& f : filters)
        mosquitto_subscribe_v5(m, nullptr, f.c_str(), 1, 0, nullptr);
    }
  }
  static void on_message(mosquitto*, void* self_ptr, const mosquitto_message* msg,
                         const mosquitto_property* props) {
    auto* self = static_cast<MqttTestClient*>(self_ptr);
    ReceivedMessage r;
    r.topic = msg->topic;
    if (msg->payloadlen > 0)
      r.payload.assign(static_cast<const char*>(msg->payload), msg->payloadlen);
    r.retained = msg->retain;
    void* data = nullptr;
    uint16_t len = 0;
    if (mosquitto_property_read_binary(props, MQTT_PROP_CORRELATION_DATA, &data, &len, false)) {
      r.correlation.assign(static_cast<const char*>(data), len);
      free(data);
    }
    std::lock_guard lock(self->mutex_);
    self->messages_.push_back(std::move(r));
  }

  mosquitto* m_ = nullptr;
  int port_;
  bool clean_;
  std::mutex mutex_;
  int connack_ = -1;
  std::vector<std::string> filters_;
  std::vector<ReceivedMessage> messages_;
};

}  // namespace roboclean::testing
