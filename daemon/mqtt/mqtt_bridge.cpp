#include "daemon/mqtt/mqtt_bridge.hpp"

#include <fmt/format.h>

#include "base/caught.hpp"
#include "base/logging.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::mqtt_bridge {

using mqtt::Delivery;
using nlohmann::json;

MqttBridge::MqttBridge(BridgeOptions options, Executor& executor, FleetControl& fleet,
                       api::Controller& controller, store::Store& store,
                       const api::ServiceInfo& info, mqtt::MqttLink& link)
    : options_(std::move(options)),
      topics_(options_.topics),
      executor_(executor),
      fleet_(fleet),
      controller_(controller),
      store_(store),
      info_(info),
      link_(link),
      log_(logger("mqtt")) {}

MqttBridge::~MqttBridge() {
  stop();
}

void MqttBridge::start() {
  const std::string& r = topics_.root;
  for (const char* f : {"/robots/+/command", "/robots/+/ha/command", "/robots/+/ha/send_command",
                        "/tasks/request", "/zones/+/clean", "/alerts/+/acknowledge"}) {
    link_.subscribe(r + f);
  }
  if (!topics_.discovery.empty()) {
    link_.subscribe(topics_.ha_status());
    link_.subscribe(topics_.discovery + "/+/+/config");  // ours left over from before: removed
  }
  running_ = true;
  read_open_alerts();
  schedule_refresh();
}

void MqttBridge::stop() {
  running_ = false;
  if (timer_ != 0) executor_.cancel(timer_);
  timer_ = 0;
}

void MqttBridge::schedule_refresh() {
  timer_ = executor_.schedule_after(options_.refresh, [this] {
    timer_ = 0;
    if (!running_) return;
    refresh();
    schedule_refresh();
  });
}

std::vector<EntityConfig> MqttBridge::entities() const {
  std::vector<EntityConfig> all;
  if (topics_.discovery.empty()) return all;
  auto add = [&all](std::vector<EntityConfig> more) {
    for (auto& e : more)
      all.push_back(std::move(e));
  };
  add(fleet_entities(topics_, options_.version, fleet_.zones()));
  for (const RobotView& r : fleet_.robots())
    add(robot_entities(topics_, options_.version, r));
  for (const SensorEntry& s : options_.sensors)
    add(sensor_entities(topics_, options_.version, s));
  return all;
}

// Every config again (a reconnect, HA's birth), and an empty retained config for each one sent
// before that is no longer part of the fleet (a zone removed by a reload).
void MqttBridge::publish_discovery() {
  std::set<std::string> now;
  for (const EntityConfig& e : entities()) {
    std::string topic = e.topic(topics_);
    link_.publish({topic, api::safe_dump(e.config), Delivery::State, true, {}});
    now.insert(std::move(topic));
  }
  for (const std::string& gone : published_) {
    if (!now.contains(gone)) link_.publish({gone, "", Delivery::State, true, {}});
  }
  published_ = std::move(now);
  for (const RobotView& r : fleet_.robots())
    robots_.insert(r.id);
}

void MqttBridge::publish_state(const std::string& topic, const json& value) {
  std::string text = api::safe_dump(value);
  auto& last = last_state_[topic];
  if (last == text) return;
  last = text;
  link_.publish({topic, std::move(text), Delivery::State, true, {}});
}

void MqttBridge::publish_event(const std::string& topic, const json& value) {
  link_.publish({topic, api::safe_dump(value), Delivery::Event, false, {}});
}

void MqttBridge::on_connected() {
  try {
    last_state_.clear();  // a broker without persistence has forgotten every retained value
    publish_discovery();
    for (const RobotView& r : fleet_.robots())
      publish_robot(r);
    publish_zones();
    read_open_alerts();
    refresh();
  } catch (const std::exception& e) {
    count_caught("mqtt");
    log_->error("publishing after a connect: {}", e.what());
  }
}

void MqttBridge::publish_robot(const RobotView& r) {
  if (!topics_.discovery.empty() && !robots_.contains(r.id)) {
    robots_.insert(r.id);  // a robot found after start (a Valetudo robot answering late)
    for (const EntityConfig& e : robot_entities(topics_, options_.version, r)) {
      link_.publish({e.topic(topics_), api::safe_dump(e.config), Delivery::State, true, {}});
      published_.insert(e.topic(topics_));
    }
  }
  json view = api::to_json(r);
  const char* state = ha_vacuum_state(r);
  publish_state(topics_.robot_state(r.id), {{"v", 1},
                                            {"robot", view},
                                            {"ha_state", state},
                                            {"battery", r.status ? json(r.status->charge) : json()},
                                            {"charging", r.status && r.status->charging}});
  publish_state(topics_.robot_ha_state(r.id), {{"state", state}});
  publish_state(topics_.robot_ha_attributes(r.id),
                {{"task", view["running"]},
                 {"queue", r.tasks},
                 {"online", r.online},
                 {"in_service", r.in_service},
                 {"held", r.held},
                 {"raw_state", view["status"].is_object() ? view["status"]["state"] : json()},
                 {"error", r.last_error}});
}

// Alerts change only by the events the hub passes on (alert_event()): the store is read then,
// not at every refresh.
void MqttBridge::read_open_alerts() {
  auto alerts = store_.alerts(true, 10'000);
  if (!alerts) {
    log_->warn("open alerts not read: {}", alerts.error().message);
    open_alerts_.reset();
    return;
  }
  open_alerts_.emplace();
  for (const auto& a : *alerts)
    ++(*open_alerts_)[a.sensor];
}

int64_t MqttBridge::open_of(const std::string& sensor) const {
  if (!open_alerts_) return 0;
  auto it = open_alerts_->find(sensor);
  return it == open_alerts_->end() ? 0 : it->second;
}

void MqttBridge::publish_zones() {
  json zones = json::array();
  for (const Zone& z : fleet_.zones())
    zones.push_back(api::to_json(z));
  publish_state(topics_.zones(), {{"v", 1}, {"zones", zones}});
}

void MqttBridge::refresh() {
  const TimePoint now = executor_.now();
  int64_t open = 0, overdue = 0;
  for (const TaskRecord& t : fleet_.tasks()) {
    if (is_final(t.task.state)) continue;
    ++open;
    overdue += t.task.deadline < now ? 1 : 0;
  }
  json fleet{{"v", 1},
             {"open_tasks", open},
             {"overdue_tasks", overdue},
             {"robots", fleet_.robots().size()}};
  if (open_alerts_) {
    int64_t n = 0;
    for (const auto& [sensor, count] : *open_alerts_)
      n += count;
    fleet["open_alerts"] = n;
  }
  publish_state(topics_.fleet_status(), fleet);
  std::map<std::string, api::SensorStatus> statuses;
  if (info_.sensors) {
    for (auto& s : info_.sensors())
      statuses[s.name] = s;
  }
  for (const SensorEntry& s : options_.sensors) {
    json state{{"v", 1},
               {"name", s.name},
               {"zone", s.zone ? json(*s.zone) : json()},
               {"robot", s.robot ? json(*s.robot) : json()},
               {"open_alerts", open_of(s.name)},
               {"allergen", open_of(s.name) > 0}};
    if (auto it = statuses.find(s.name); it != statuses.end()) {
      state["status"] = it->second.warming_up ? "warming up" : "scanning";
      // Not the scan count: it moves every second and would make a retained write of each.
      state["hits"] = it->second.hits;
      state["errors"] = it->second.errors;
    } else {
      state["status"] = "unknown";
    }
    publish_state(topics_.sensor_state(s.name), state);
  }
}

void MqttBridge::on_task_changed(const TaskRecord& task) {
  publish_event(topics_.task_events(), {{"v", 1}, {"event", "task"}, {"task", api::to_json(task)}});
}

void MqttBridge::on_robot_changed(const RobotView& robot) {
  publish_robot(robot);
}

void MqttBridge::on_zones_changed() {
  publish_discovery();
  publish_zones();
}

void MqttBridge::on_event(std::string_view kind, std::string_view data) {
  if (kind != "alert" && kind != "alert_acknowledged") return;
  try {
    alert_event(kind, data);
  } catch (const std::exception& e) {
    count_caught("mqtt");
    log_->error("alert {} not published: {}", kind, e.what());
  }
}

void MqttBridge::alert_event(std::string_view kind, std::string_view data) {
  json alert = json::parse(data, nullptr, false);
  if (alert.is_object() && alert.contains("alert")) alert = alert["alert"];
  if (!alert.is_object() || !alert.contains("id")) return;
  const bool raised = kind == "alert";
  const char* type = raised ? "allergen_detected" : "allergen_acknowledged";
  json event{{"v", 1}, {"event", type}, {"alert", alert}};
  if (raised) {
    if (auto stored = store_.alert(alert["id"].get<int64_t>()); stored && stored->has_value()) {
      event["spectrum"] = api::alert_evidence(**stored);
    }
  }
  publish_event(topics_.alert_events(), event);
  json ha{{"event_type", type}};
  for (const char* key : {"id", "allergen", "confidence", "zone", "robot", "task", "at"}) {
    if (alert.contains(key)) ha[key == std::string_view("id") ? "alert" : key] = alert[key];
  }
  if (!raised) ha["by"] = alert.value("acknowledged_by", "");
  publish_event(topics_.sensor_event(alert.value("sensor", "")), ha);
  read_open_alerts();
  refresh();
}

void MqttBridge::on_message(mqtt::InMessage message) {
  try {
    handle(parse_inbound(topics_, message));
  } catch (const std::exception& e) {
    count_caught("mqtt");
    log_->error("message on {} dropped: {}", api::quote_bytes(message.topic), e.what());
  }
}

void MqttBridge::handle(Inbound in) {
  using K = Inbound::Kind;
  api::ApiRequest request;
  request.body = in.body;
  request.client = in.client;
  if (in.kind == K::RobotCommand || in.kind == K::AlertAcknowledge) {
    request.params["id"] = std::to_string(in.id);
  }
  switch (in.kind) {
    case K::Ignore:
      return;
    case K::Invalid:
      log_->warn("refused: {}", in.error);
      answer(in, api::error_reply(400, in.error));
      return;
    case K::HaStatus:
      if (in.online) {
        log_->info("Home Assistant is online: discovery sent again");
        on_connected();
      }
      return;
    case K::RetainedConfig: {
      // Left from an earlier run: published_ holds this run's configs (sent at the connect,
      // before the broker replays the retained ones).
      std::string topic = topics_.config_topic(in.component, in.object_id);
      if (!published_.contains(topic)) {
        log_->info("entity {} is no longer part of the fleet: removed from discovery",
                   in.object_id);
        link_.publish({topic, "", Delivery::State, true, {}});
      }
      return;
    }
    case K::RobotStart:
      handle_start(std::move(in));
      return;
    case K::RobotCommand:
      carry_out(in, controller_.command_robot(request));
      return;
    case K::TaskRequest:
      carry_out(in, controller_.add_task(request));
      return;
    case K::AlertAcknowledge:
      carry_out(in, controller_.acknowledge_alert(request));
      return;
  }
}

// HA's "start": a paused robot resumes, one out of service returns to it; an idle robot in
// service takes work from the queue by itself, so there is nothing to start.
void MqttBridge::handle_start(Inbound in) {
  for (const RobotView& r : fleet_.robots()) {
    if (r.id != in.id) continue;
    const char* command = nullptr;
    if (!r.in_service) {
      command = "return_to_service";
    } else if (r.status && r.status->state == RobotState::Paused) {
      command = "resume";
    }
    if (command == nullptr) {
      answer(in, api::error_reply(409, fmt::format("robot {} is in service and not paused: it "
                                                   "takes work from the queue by itself",
                                                   r.id)));
      return;
    }
    api::ApiRequest request;
    request.params["id"] = std::to_string(r.id);
    request.body = json{{"command", command}}.dump();
    request.client = in.client;
    carry_out(in, controller_.command_robot(request));
    return;
  }
  answer(in, api::error_reply(404, fmt::format("no robot {}", in.id)));
}

void MqttBridge::carry_out(const Inbound& in, api::ApiReply reply) {
  if (!reply.later) {
    answer(in, reply);
    return;
  }
  auto later = std::move(reply.later);
  later([this, in](api::ApiReply done) { answer(in, done); });
}

void MqttBridge::answer(const Inbound& in, const api::ApiReply& reply) {
  if (reply.status >= 400) {
    log_->info("{} from {}: {} {}", in.kind == Inbound::Kind::Invalid ? "refused" : "not done",
               in.client.empty() ? "mqtt" : in.client, reply.status,
               api::quote_bytes(reply.body, 200));
  }
  if (in.reply_to.empty()) return;
  json body = json::parse(reply.body, nullptr, false);
  if (body.is_discarded()) body = reply.body;
  link_.publish(
      {in.reply_to,
       api::safe_dump({{"status", reply.status}, {"ok", reply.status < 300}, {"body", body}}),
       Delivery::Event, false, in.correlation});
}

}  // namespace roboclean::mqtt_bridge
