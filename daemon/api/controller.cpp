#include "daemon/api/controller.hpp"

#include <fmt/format.h>

#include <charconv>
#include <nlohmann/json.hpp>

#include "base/caught.hpp"
#include "daemon/api/handler_support.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::api {

using nlohmann::json;

ApiReply error_reply(int status, std::string_view message) {
  return {status, safe_dump(json{{"error", message}})};
}

int status_for(Errc code) {
  switch (code) {
    case Errc::Invalid:
      return 400;
    case Errc::NotFound:
      return 404;
    case Errc::Rejected:
    case Errc::NotOnBase:
      return 409;
    case Errc::Unsupported:
      return 501;
    case Errc::Offline:
    case Errc::Transport:
    case Errc::Protocol:
    case Errc::Timeout:
      return 503;
    case Errc::Io:
      return 500;
  }
  return 500;
}

Controller::Controller(Clock& clock, FleetControl& fleet, store::Store& store,
                       TaskIntakePort& intake, Metrics& metrics, const ServiceInfo& info,
                       Duration default_deadline)
    : clock_(clock),
      fleet_(fleet),
      store_(store),
      intake_(intake),
      metrics_(metrics),
      info_(info),
      default_deadline_(default_deadline),
      fleet_robot_control_(fleet, [this](RobotId robot, RobotCommand command,
                                         const std::string& actor, const Result<void>& result) {
        record_command(robot, command, actor, result);
      }) {}

ApiReply Controller::map(const ApiRequest&) {
  if (!info_.map) return error_reply(404, "no factory map is configured");
  // The map never changes under a pointer, so it is rendered once (it is the biggest reply and
  // the dashboard asks for it on every load); a reload that swaps the map renders anew.
  if (map_rendered_ != info_.map) {
    map_body_ = render_map(*info_.map);
    map_rendered_ = info_.map;
  }
  return {200, map_body_};
}

std::string Controller::render_map(const FactoryMap& map) {
  const Grid& g = map.grid;
  json rows = json::array();
  for (int32_t y = 0; y < g.height(); ++y) {
    std::string row(size_t(g.width()), 'E');
    for (int32_t x = 0; x < g.width(); ++x) {
      CellKind k = g.at(Cell{x, y});
      row[size_t(x)] = k == CellKind::Obstacle ? 'O' : k == CellKind::Base ? 'B' : 'E';
    }
    rows.push_back(std::move(row));
  }
  json bases = json::array();
  for (size_t i = 0; i < g.bases().size(); ++i)
    bases.push_back({{"robot", i + 1}, {"x", g.bases()[i].x}, {"y", g.bases()[i].y}});
  return safe_dump(
      {{"width", g.width()}, {"height", g.height()}, {"rows", rows}, {"bases", bases}});
}

ApiReply Controller::sensors(const ApiRequest&) {
  json out = json::array();
  if (!info_.sensors) return ok(out);
  for (const auto& s : info_.sensors()) {
    out.push_back({{"id", s.name},
                   {"link", s.link},
                   {"scans", s.scans},
                   {"references", s.references},
                   {"rejected", s.rejected},
                   {"unknown", s.unknown},
                   {"positives", s.positives},
                   {"errors", s.errors},
                   {"hits", s.hits},
                   {"labels", s.labels},
                   {"warm_up_ms", s.warm_up_ms},
                   {"warming_up", s.warming_up},
                   {"warm_up_remaining_ms", s.warm_up_remaining_ms},
                   {"white_refused", s.white_refused},
                   {"drift_rereferences", s.drift_rereferences}});
  }
  return ok(out);
}

// Open tasks as the fleet holds them; finished ones leave memory, so the store counts those.
std::map<TaskState, int64_t> Controller::task_counts(std::map<TaskState, int64_t> counts) {
  if (auto stored = store_.count_tasks()) {
    for (const auto& [state, n] : *stored) {
      if (is_final(state)) counts[state] = n;
    }
  }
  return counts;
}

ApiReply Controller::status(const ApiRequest&) {
  const FleetCounts fleet = fleet_.counts();
  json tasks = json::object();
  for (int s = 0; s <= int(TaskState::Cancelled); ++s)
    tasks[to_string(TaskState(s))] = 0;
  for (const auto& [state, n] : task_counts(fleet.open_tasks))
    tasks[to_string(state)] = n;
  auto open_alerts = store_.alerts(true, 10'000);
  json voice = {{"enabled", false}};
  if (info_.voice) {
    VoiceCounts v = info_.voice();
    voice = {{"enabled", true},
             {"utterances", v.utterances},
             {"woken", v.woken},
             {"asked_again", v.asked_again},
             {"carried_out", v.carried_out},
             {"failures", v.failures}};
  }
  return ok({{"service", "robocleand"},
             {"version", info_.version},
             {"backend", info_.backend},
             {"strategy", info_.strategy},
             {"started", format_time(info_.started)},
             {"now", format_time(clock_.now())},
             {"robots", {{"total", fleet.robots}, {"online", fleet.online}}},
             {"tasks", tasks},
             {"zones", fleet_.zones().size()},
             {"open_alerts", open_alerts ? open_alerts->size() : 0},
             {"api", info_.endpoints},
             {"reloads", info_.reloads},
             {"last_reload_error", info_.last_reload_error},
             {"restart_needed", info_.restart_needed},
             {"voice", voice},
             {"mqtt", mqtt_json()},
             {"caught_exceptions", caught_counts()}});
}

ApiReply Controller::auctions(const ApiRequest& r) {
  ApiReply reply;
  bool bad = false;
  size_t limit = limit_param(r, 50, reply, bad);
  if (bad) return reply;
  json out = json::array();
  for (const auto& a : fleet_.recent_auctions(limit))
    out.push_back(to_json(a));
  return ok(out);
}

ApiReply Controller::metrics(const ApiRequest&) {
  std::optional<VoiceCounts> voice;
  if (info_.voice) voice = info_.voice();
  std::optional<MqttCounts> mqtt;
  if (info_.mqtt) mqtt = info_.mqtt();
  return {200,
          metrics_.render(fleet_.robots(), task_counts(fleet_.counts().open_tasks),
                          fleet_.zones().size(), voice, mqtt),
          "text/plain; version=0.0.4"};
}

json Controller::mqtt_json() const {
  if (!info_.mqtt) return {{"enabled", false}};
  MqttCounts m = info_.mqtt();
  return {{"enabled", true},
          {"connected", m.connected},
          {"connects", m.connects},
          {"connect_failures", m.connect_failures},
          {"published", m.published},
          {"refused", m.refused},
          {"received", m.received},
          {"dropped_state", m.dropped_state},
          {"dropped_events", m.dropped_events},
          {"queued", m.queued}};
}

}  // namespace roboclean::api
