// MqttLink on libmosquitto's C API (MQTT 5). One thread of ours runs the client: it connects,
// runs mosquitto_loop(), feeds it from the bounded outbox, and on any error or a refused
// CONNACK destroys the client and builds a new one after a backoff. libmosquitto's own loop
// thread is not used: in 2.0.11 it stops for good on some errors, and its offline queue has no
// bound. Every libmosquitto call is made on that one thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "base/executor.hpp"
#include "mqtt_client/link_options.hpp"
#include "mqtt_client/mqtt_link.hpp"
#include "mqtt_client/outbox.hpp"

struct mosquitto;
struct mosquitto_message;
typedef struct mqtt5__property mosquitto_property;

namespace spdlog {
class logger;
}

namespace roboclean::mqtt {

class MosquittoLink final : public MqttLink {
 public:
  /// @p on_connected and @p on_message run on @p executor.
  MosquittoLink(LinkOptions options, Executor& executor, ConnectedHandler on_connected,
                MessageHandler on_message);
  ~MosquittoLink() override;
  MosquittoLink(const MosquittoLink&) = delete;
  MosquittoLink& operator=(const MosquittoLink&) = delete;

  void start();
  /// Publishes "offline" on the availability topic, gives the outbox up to @p grace to reach the
  /// broker, disconnects and joins the thread. Call on the executor; no handler runs after it.
  void stop(Duration grace = Duration{2'000});

  void publish(OutMessage message) override;
  void subscribe(const std::string& filter) override;
  LinkCounts counts() const override;

 private:
  void run();
  bool open();
  void close();
  void wait(Duration d);
  void drain();
  void subscribe_new();
  void announce();
  void finish(Duration grace);
  void deliver(std::function<void()> fn);

  static void on_connect(mosquitto* m, void* self, int rc, int flags, const mosquitto_property* p);
  static void on_disconnect(mosquitto* m, void* self, int rc, const mosquitto_property* p);
  static void on_publish(mosquitto* m, void* self, int mid, int rc, const mosquitto_property* p);
  static void on_message(mosquitto* m, void* self, const mosquitto_message* message,
                         const mosquitto_property* p);

  const LinkOptions options_;
  Executor& executor_;
  ConnectedHandler on_connected_;
  MessageHandler on_message_;
  std::shared_ptr<spdlog::logger> log_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);  // read and cleared on the executor

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  Outbox outbox_;
  std::set<std::string> filters_;
  std::vector<std::string> new_filters_;  // not yet sent in this session
  LinkCounts counts_;
  std::atomic<bool> stopping_{false};
  Duration grace_{2'000};

  // The thread's own.
  mosquitto* client_ = nullptr;
  bool connected_ = false;
  bool just_connected_ = false;
  bool lost_ = false;
  SteadyTime opened_at_{};
  std::thread thread_;
};

}  // namespace roboclean::mqtt
