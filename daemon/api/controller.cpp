#include "daemon/api/controller.hpp"

#include <fmt/format.h>

#include <charconv>
#include <nlohmann/json.hpp>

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
      default_deadline_(default_deadline) {}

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
                   {"labels", s.labels}});
  }
  return ok(out);
}

// Open tasks as the fleet holds them; finished ones leave memory, so the store counts those.
std::map<TaskState, int64_t> Controller::task_counts() {
  std::map<TaskState, int64_t> counts;
  for (const auto& t : fleet_.tasks()) {
    if (!is_final(t.task.state)) ++counts[t.task.state];
  }
  if (auto stored = store_.count_tasks()) {
    for (const auto& [state, n] : *stored) {
      if (is_final(state)) counts[state] = n;
    }
  }
  return counts;
}

ApiReply Controller::status(const ApiRequest&) {
  auto robots = fleet_.robots();
  int online = 0;
  for (const auto& r : robots)
    online += r.status && r.last_error.empty() ? 1 : 0;
  json tasks = json::object();
  for (int s = 0; s <= int(TaskState::Cancelled); ++s)
    tasks[to_string(TaskState(s))] = 0;
  for (const auto& [state, n] : task_counts())
    tasks[to_string(state)] = n;
  auto open_alerts = store_.alerts(true, 10'000);
  return ok({{"service", "robocleand"},
             {"version", info_.version},
             {"backend", info_.backend},
             {"strategy", info_.strategy},
             {"started", format_time(info_.started)},
             {"now", format_time(clock_.now())},
             {"robots", {{"total", robots.size()}, {"online", online}}},
             {"tasks", tasks},
             {"zones", fleet_.zones().size()},
             {"open_alerts", open_alerts ? open_alerts->size() : 0},
             {"api", info_.endpoints},
             {"reloads", info_.reloads},
             {"last_reload_error", info_.last_reload_error},
             {"restart_needed", info_.restart_needed}});
}

ApiReply Controller::robots(const ApiRequest&) {
  json out = json::array();
  for (const auto& r : fleet_.robots())
    out.push_back(to_json(r));
  return ok(out);
}

ApiReply Controller::robot(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  for (const auto& v : fleet_.robots()) {
    if (v.id == *id) return ok(to_json(v));
  }
  return error_reply(404, fmt::format("no robot {}", *id));
}

ApiReply Controller::tasks(const ApiRequest& r) {
  store::TaskFilter f;
  ApiReply reply;
  bool bad = false;
  f.limit = limit_param(r, 1000, reply, bad);
  if (bad) return reply;
  for (const auto& [key, value] : r.query) {
    if (key == "state") {
      if (value == "unfinished") {
        f.unfinished_only = true;
      } else if (auto s = task_state_from_string(value)) {
        f.state = s;
      } else {
        return error_reply(400, fmt::format("state: \"{}\" is not queued, announced, allocated, "
                                            "running, done, failed, cancelled or unfinished",
                                            value));
      }
    } else if (key == "origin") {
      f.origin = task_origin_from_string(value);
      if (!f.origin) {
        return error_reply(400, fmt::format("origin: \"{}\" is not schedule, operator, speech or "
                                            "allergen",
                                            value));
      }
    } else if (key == "zone" || key == "robot") {
      auto v = to_int(value);
      if (!v) return error_reply(400, fmt::format("{}: must be an integer", key));
      if (key == "zone") {
        f.zone = *v;
      } else {
        f.robot = RobotId(*v);
      }
    } else if (key != "limit") {
      return error_reply(
          400, fmt::format("{}: unknown filter (state, zone, robot, origin, limit)", key));
    }
  }
  auto found = store_.tasks(f);
  if (!found) return failed(found.error());
  json out = json::array();
  for (const auto& t : *found)
    out.push_back(to_json(t));
  return ok(out);
}

ApiReply Controller::task(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  auto found = store_.task(*id);
  if (!found) return failed(found.error());
  if (!found->has_value()) return error_reply(404, fmt::format("no task {}", *id));
  json out = to_json(**found);
  json history = json::array();
  if (auto h = store_.history(*id)) {
    for (const auto& e : *h)
      history.push_back(to_json(e));
  }
  out["history"] = history;
  return ok(out);
}

ApiReply Controller::add_task(const ApiRequest& r) {
  ApiReply reply;
  auto body = object_body(r, {"zone", "deadline", "within", "priority", "note"}, reply);
  if (!body) return reply;
  TaskRequest req;
  req.origin = TaskOrigin::Operator;
  auto zones = fleet_.zones();
  const json& zone = (*body)["zone"];
  const Zone* z = nullptr;
  if (zone.is_number_integer()) {
    z = find_zone(zones, std::to_string(zone.get<int64_t>()));
  } else if (zone.is_string()) {
    z = find_zone(zones, zone.get<std::string>());
  } else {
    return error_reply(400, "zone: required, a zone id, name or alias");
  }
  if (z == nullptr) return error_reply(404, fmt::format("zone: no zone {}", safe_dump(zone)));
  req.zone = z->id;
  TimePoint now = clock_.now();
  req.deadline = now + default_deadline_;
  if (body->contains("deadline") && body->contains("within")) {
    return error_reply(400, "deadline: give deadline or within, not both");
  }
  if (auto d = body->find("deadline"); d != body->end()) {
    std::optional<TimePoint> t;
    if (d->is_string()) {
      std::string s = d->get<std::string>();
      if (auto minutes = parse_time_of_day(s)) {
        t = next_time_of_day(now, *minutes);
      } else {
        t = parse_time(s);
      }
    }
    if (!t) {
      return error_reply(400,
                         "deadline: must be HH:MM (the next such time) or an ISO 8601 UTC "
                         "time such as 2024-05-01T06:00:00Z");
    }
    req.deadline = *t;
  }
  if (auto w = body->find("within"); w != body->end()) {
    auto d = w->is_string() ? parse_duration(w->get<std::string>()) : std::nullopt;
    if (!d) return error_reply(400, "within: must be a duration such as \"90m\" or \"2h\"");
    req.deadline = now + *d;
  }
  if (auto p = body->find("priority"); p != body->end()) {
    if (!p->is_number_integer() || p->get<int64_t>() < 0 || p->get<int64_t>() > 1000) {
      return error_reply(400, "priority: must be an integer from 0 (most urgent) to 1000");
    }
    req.priority = p->get<int32_t>();
  }
  if (auto n = body->find("note"); n != body->end()) {
    if (!n->is_string()) return error_reply(400, "note: must be a string");
    req.note = n->get<std::string>();
  }
  if (req.note.empty()) req.note = "operator " + r.client;
  auto task = intake_.submit(req, r.client);
  if (!task) return failed(task.error());
  return ok(to_json(*task), 201);
}

ApiReply Controller::cancel_task(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  // The store first (a robot once stopped cannot be unstopped): a refused write (a full disk,
  // 503) leaves the task running in both.
  std::optional<TaskRecord> before = fleet_.task(*id);
  if (!before) {
    // Finished tasks leave memory once stored: the store says what became of them.
    auto stored = store_.task(*id);
    if (stored && stored->has_value() && is_final((**stored).task.state)) {
      return error_reply(409,
                         fmt::format("task {}: already {}", *id, to_string((**stored).task.state)));
    }
  }
  if (before && !is_final(before->task.state)) {
    TaskRecord cancelled = *before;
    cancelled.task.state = TaskState::Cancelled;
    cancelled.finished = clock_.now();
    if (auto saved = store_.save_task(cancelled, clock_.now(), store::Sync::Durable); !saved)
      return failed(saved.error());
  }
  if (auto c = fleet_.cancel(*id); !c) {
    if (before) (void)store_.save_task(*before, clock_.now(), store::Sync::Durable);
    return failed(c.error());
  }
  // The fleet reports the change to the recorder too; storing it here makes the reply durable.
  if (auto t = fleet_.task(*id)) {
    if (auto saved = store_.save_task(*t, clock_.now(), store::Sync::Durable); !saved)
      return failed(saved.error());
    return ok(to_json(*t));
  }
  return ok({{"id", *id}, {"state", "cancelled"}});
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

ApiReply Controller::speech(const ApiRequest& r) {
  ApiReply reply;
  auto body = object_body(r, {"phrase"}, reply);
  if (!body) return reply;
  auto phrase = body->find("phrase");
  if (phrase == body->end() || !phrase->is_string() || phrase->get<std::string>().empty()) {
    return error_reply(400, "phrase: required, what the person said");
  }
  auto task = intake_.speech(phrase->get<std::string>(), default_deadline_, 1, r.client);
  if (!task) return failed(task.error());
  return ok(to_json(*task), 201);
}

ApiReply Controller::metrics(const ApiRequest&) {
  return {200, metrics_.render(fleet_.robots(), task_counts(), fleet_.zones().size()),
          "text/plain; version=0.0.4"};
}

}  // namespace roboclean::api
