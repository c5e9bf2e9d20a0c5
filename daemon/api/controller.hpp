// The control API's handlers, free of HTTP: each takes a parsed request and returns a status and
// a JSON body. They run on the agents' executor (HttpApi marshals every request there), so they
// may call FleetControl and the Store directly.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agents/factory_map.hpp"
#include "agents/fleet.hpp"
#include "agents/floor_view.hpp"
#include "base/executor.hpp"
#include "daemon/api/event_hub.hpp"
#include "daemon/api/metrics.hpp"
#include "daemon/api/robot_control_port.hpp"
#include "daemon/api/service_port.hpp"
#include "daemon/api/speech_executor.hpp"
#include "daemon/store/store.hpp"

namespace roboclean::api {

struct ApiRequest {
  std::map<std::string, std::string> params;  // from the path: "id"
  std::multimap<std::string, std::string> query;
  std::string body;
  std::string client;  // who asked, for the log and alert acknowledgements
};

struct ApiReply {
  using Deliver = std::function<void(ApiReply)>;
  ApiReply() = default;
  ApiReply(int status_code, std::string body_text, std::string type = "application/json")
      : status(status_code), body(std::move(body_text)), content_type(std::move(type)) {}
  int status = 200;
  std::string body;
  std::string content_type = "application/json";
  // Set when the answer comes later (a command on its way to a robot): the loop calls it with
  // a function that takes the answer; that is called once, on the loop.
  std::function<void(Deliver)> later;
  std::vector<std::pair<std::string, std::string>> headers{};  // more response headers
};

// Facts about the service that /status reports.
struct ServiceInfo {
  std::string version;
  std::string backend;
  std::string strategy;
  TimePoint started{};
  std::vector<std::string> endpoints;
  uint64_t reloads = 0;
  std::string last_reload_error;
  std::vector<std::string> restart_needed;  // changed settings that wait for a restart
  std::shared_ptr<const FactoryMap> map;    // the factory map, for /map (null: none configured)
  std::function<std::vector<SensorStatus>()> sensors;  // thread-safe; empty: none
  std::function<VoiceCounts()> voice;                  // thread-safe; empty: no [speech]
  std::function<MqttCounts()> mqtt;                    // thread-safe; empty: no [mqtt]
  Duration step{1000};         // one estimate step in factory time (deadline risk)
  FloorView* floor = nullptr;  // the simulated floor (on the loop only); null for real robots
};

ApiReply error_reply(int status, std::string_view message);
// The robots of a floor view as /api/v1/floor and the "floor" event show them.
nlohmann::json floor_robots_json(const std::vector<FloorView::RobotSpot>& spots);
int status_for(Errc code);

class Controller {
 public:
  Controller(Clock& clock, FleetControl& fleet, store::Store& store, TaskIntakePort& intake,
             Metrics& metrics, const ServiceInfo& info, Duration default_deadline);

  ApiReply status(const ApiRequest& r);
  ApiReply robots(const ApiRequest& r);
  ApiReply robot(const ApiRequest& r);
  ApiReply command_robot(const ApiRequest& r);
  ApiReply zones(const ApiRequest& r);
  ApiReply add_zone(const ApiRequest& r);
  ApiReply update_zone(const ApiRequest& r);
  ApiReply delete_zone(const ApiRequest& r);
  ApiReply tasks(const ApiRequest& r);
  ApiReply task(const ApiRequest& r);
  ApiReply add_task(const ApiRequest& r);
  ApiReply cancel_task(const ApiRequest& r);
  ApiReply update_task(const ApiRequest& r);
  ApiReply alerts(const ApiRequest& r);
  ApiReply alert(const ApiRequest& r);
  ApiReply acknowledge_alert(const ApiRequest& r);
  ApiReply record(const ApiRequest& r);
  ApiReply auctions(const ApiRequest& r);
  ApiReply speech(const ApiRequest& r);
  ApiReply map(const ApiRequest& r);
  ApiReply floor(const ApiRequest& r);
  ApiReply sensors(const ApiRequest& r);
  ApiReply metrics(const ApiRequest& r);

  void set_default_deadline(Duration d) { default_deadline_ = d; }
  // Where operator commands are announced live (optional).
  void set_event_hub(EventHub* hub) { hub_ = hub; }

  /// What /api/v1/speech and the voice front end use (speech_handler.cpp); robot commands go
  /// to the fleet unless set_robot_control() says otherwise (tests).
  SpeechExecutor& speech_executor();
  void set_robot_control(RobotControlPort& robots);
  /// A sentence from the voice front end or the API, carried out on the executor.
  SpeechOutcome say(std::string_view text, const SpeechSource& source);

 private:
  static std::string render_map(const FactoryMap& map);
  // Logs an operator's robot command with who gave it, keeps it in the event log, announces it.
  void record_command(RobotId robot, RobotCommand command, const std::string& actor,
                      const Result<void>& result);
  void keep_service_state(RobotId robot, RobotCommand command, const std::string& actor);
  // Puts @p zone into the fleet and the store (controller_zones.cpp); 201 or 200 on success.
  ApiReply store_zone(const Zone& zone, int status);
  std::map<TaskState, int64_t> task_counts(std::map<TaskState, int64_t> open);
  nlohmann::json mqtt_json() const;

  Clock& clock_;
  FleetControl& fleet_;
  store::Store& store_;
  TaskIntakePort& intake_;
  Metrics& metrics_;
  const ServiceInfo& info_;
  Duration default_deadline_;
  EventHub* hub_ = nullptr;
  std::shared_ptr<const FactoryMap> map_rendered_;  // the map map_body_ shows (held: no reuse)
  std::string map_body_;
  FleetRobotControl fleet_robot_control_;
  RobotControlPort* robot_control_ = &fleet_robot_control_;
  std::unique_ptr<SpeechExecutor> speech_;
};

}  // namespace roboclean::api
