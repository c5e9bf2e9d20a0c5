// The fleet on MQTT: Home Assistant discovery, the v1 topic tree's state and events, and
// commands from the broker carried out through the control API's own handlers (the same checks,
// answers and hygiene record as HTTP). Runs on the agents' executor, like every FleetObserver;
// the link's handlers are posted there.
#pragma once

#include <spdlog/logger.h>

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "agents/fleet.hpp"
#include "base/executor.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/mqtt/discovery.hpp"
#include "daemon/mqtt/inbound.hpp"
#include "daemon/mqtt/topics.hpp"
#include "daemon/store/store.hpp"
#include "mqtt_client/mqtt_link.hpp"

namespace roboclean::mqtt_bridge {

struct BridgeOptions {
  Topics topics;
  std::string version;
  std::vector<SensorEntry> sensors;
  Duration refresh{1'000};  ///< fleet status and sensor states are compared this often
};

class MqttBridge final : public FleetObserver {
 public:
  MqttBridge(BridgeOptions options, Executor& executor, FleetControl& fleet,
             api::Controller& controller, store::Store& store, const api::ServiceInfo& info,
             mqtt::MqttLink& link);
  ~MqttBridge() override;
  MqttBridge(const MqttBridge&) = delete;
  MqttBridge& operator=(const MqttBridge&) = delete;

  /// Subscribes and starts the refresh timer; the first connection publishes everything.
  void start();
  void stop();

  /// The link's handlers.
  void on_connected();
  void on_message(mqtt::InMessage message);
  /// The event hub's listener: alerts and their acknowledgements.
  void on_event(std::string_view kind, std::string_view data);

  void on_task_changed(const TaskRecord& task) override;
  void on_robot_changed(const RobotView& robot) override;
  void on_zones_changed() override;

 private:
  std::vector<EntityConfig> entities() const;
  void publish_discovery();
  void publish_state(const std::string& topic, const nlohmann::json& value);
  void publish_event(const std::string& topic, const nlohmann::json& value);
  void publish_robot(const RobotView& robot);
  void refresh();
  void read_open_alerts();
  int64_t open_of(const std::string& sensor) const;
  void publish_zones();
  void schedule_refresh();
  void handle(Inbound in);
  void handle_start(Inbound in);
  void carry_out(const Inbound& in, api::ApiReply reply);
  void answer(const Inbound& in, const api::ApiReply& reply);
  void alert_event(std::string_view kind, std::string_view data);

  BridgeOptions options_;
  const Topics& topics_;
  Executor& executor_;
  FleetControl& fleet_;
  api::Controller& controller_;
  store::Store& store_;
  const api::ServiceInfo& info_;
  mqtt::MqttLink& link_;
  std::shared_ptr<spdlog::logger> log_;
  std::map<std::string, std::string> last_state_;  // retained payloads sent, by topic
  std::set<std::string> published_;                // discovery configs sent (topics)
  std::set<RobotId> robots_;                       // robots whose entities were published
  std::optional<std::map<std::string, int64_t>> open_alerts_;  // by sensor; null: unread
  Executor::TimerId timer_ = 0;
  bool running_ = false;
};

}  // namespace roboclean::mqtt_bridge
