// The tasks: the open ones from the fleet, history from the store (filters, paging), adding,
// changing a task that has not started, and cancelling.
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "agents/deadline_risk.hpp"
#include "base/logging.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/api/handler_support.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::api {
namespace {

using nlohmann::json;

// "deadline" (HH:MM, the next such time, or ISO 8601) or "within" (a duration), if given.
// nullopt with @p reply set: bad input.
std::optional<std::optional<TimePoint>> deadline_field(const json& body, TimePoint now,
                                                       ApiReply& reply) {
  if (body.contains("deadline") && body.contains("within")) {
    reply = error_reply(400, "deadline: give deadline or within, not both");
    return std::nullopt;
  }
  if (auto d = body.find("deadline"); d != body.end()) {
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
      reply = error_reply(400,
                          "deadline: must be HH:MM (the next such time) or an ISO 8601 UTC "
                          "time such as 2024-05-01T06:00:00Z");
      return std::nullopt;
    }
    return std::optional<TimePoint>(*t);
  }
  if (auto w = body.find("within"); w != body.end()) {
    auto d = w->is_string() ? parse_duration(w->get<std::string>()) : std::nullopt;
    if (!d || *d <= Duration::zero()) {
      reply = error_reply(400, "within: must be a duration such as \"90m\" or \"2h\"");
      return std::nullopt;
    }
    return std::optional<TimePoint>(now + *d);
  }
  return std::optional<TimePoint>();
}

std::optional<std::optional<int32_t>> priority_field(const json& body, ApiReply& reply) {
  auto p = body.find("priority");
  if (p == body.end()) return std::optional<int32_t>();
  if (!p->is_number_integer() || p->get<int64_t>() < 0 || p->get<int64_t>() > 1000) {
    reply = error_reply(400, "priority: must be an integer from 0 (most urgent) to 1000");
    return std::nullopt;
  }
  return std::optional<int32_t>(p->get<int32_t>());
}

std::optional<std::optional<bool>> interruptible_field(const json& body, ApiReply& reply) {
  auto i = body.find("interruptible");
  if (i == body.end()) return std::optional<bool>();
  if (!i->is_boolean()) {
    reply = error_reply(400, "interruptible: must be true or false");
    return std::nullopt;
  }
  return std::optional<bool>(i->get<bool>());
}

// A task as the API shows it, with its deadline risk while it is open.
json task_json(const TaskRecord& t, const std::vector<Zone>& zones, TimePoint now, Duration step) {
  json out = to_json(t);
  out["risk"] =
      to_string(deadline_risk(t, find_zone(zones, std::to_string(t.task.zone)), now, step));
  return out;
}

}  // namespace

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
    } else if (key == "from" || key == "to") {
      auto t = parse_time(value);
      if (!t) {
        return error_reply(400, fmt::format("{}: must be an ISO 8601 UTC time such as "
                                            "2024-05-01T06:00:00Z",
                                            key));
      }
      (key == "from" ? f.submitted_from : f.submitted_to) = *t;
    } else if (key == "offset") {
      auto v = to_int(value);
      if (!v || *v < 0 || *v > 100'000'000) {
        return error_reply(400, "offset: must be an integer from 0");
      }
      f.offset = size_t(*v);
    } else if (key != "limit") {
      return error_reply(400, fmt::format("{}: unknown filter (state, zone, robot, origin, from, "
                                          "to, offset, limit)",
                                          key));
    }
  }
  auto found = store_.tasks(f);
  if (!found) return failed(found.error());
  const auto zones = fleet_.zones();
  const TimePoint now = clock_.now();
  json out = json::array();
  for (const auto& t : *found)
    out.push_back(task_json(t, zones, now, info_.step));
  return ok(out);
}

ApiReply Controller::task(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  auto found = store_.task(*id);
  if (!found) return failed(found.error());
  if (!found->has_value()) return error_reply(404, fmt::format("no task {}", *id));
  json out = task_json(**found, fleet_.zones(), clock_.now(), info_.step);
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
  auto body = object_body(
      r, {"zone", "deadline", "within", "priority", "note", "interruptible", "robot"}, reply);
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
  if (auto d = deadline_field(*body, now, reply); !d) {
    return reply;
  } else if (*d) {
    req.deadline = **d;
  }
  if (auto p = priority_field(*body, reply); !p) {
    return reply;
  } else if (*p) {
    req.priority = **p;
  }
  if (auto i = interruptible_field(*body, reply); !i) {
    return reply;
  } else if (*i) {
    req.interruptible = **i;
  }
  if (auto n = body->find("note"); n != body->end()) {
    if (!n->is_string()) return error_reply(400, "note: must be a string");
    req.note = n->get<std::string>();
  }
  if (auto robot = body->find("robot"); robot != body->end()) {
    auto robots = fleet_.robots();
    if (!robot->is_number_integer() ||
        std::none_of(robots.begin(), robots.end(),
                     [&](const RobotView& v) { return v.id == robot->get<int64_t>(); })) {
      return error_reply(404, fmt::format("robot: no robot {}", safe_dump(*robot)));
    }
    req.robot = robot->get<RobotId>();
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

// PATCH /api/v1/tasks/{id} {"priority": 0, "deadline": "15:00" | "within": "30m",
// "interruptible": false}. Priority and deadline only before the task starts (it is auctioned
// again); whether urgent work may suspend it, until it ends.
ApiReply Controller::update_task(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  auto body = object_body(r, {"priority", "deadline", "within", "interruptible"}, reply);
  if (!body) return reply;
  auto deadline = deadline_field(*body, clock_.now(), reply);
  if (!deadline) return reply;
  auto priority = priority_field(*body, reply);
  if (!priority) return reply;
  auto interruptible = interruptible_field(*body, reply);
  if (!interruptible) return reply;
  if (!*deadline && !*priority && !*interruptible) {
    return error_reply(400, "body: give priority, deadline, within or interruptible");
  }
  auto before = fleet_.task(*id);
  if (!before) {
    if (auto stored = store_.task(*id); stored && stored->has_value()) {
      return error_reply(409, fmt::format("task {}: already {}; only a task that has not "
                                          "started can be changed",
                                          *id, to_string((*stored)->task.state)));
    }
    return error_reply(404, fmt::format("no task {}", *id));
  }
  bool reauction = *deadline || *priority;
  bool moved = false;  // what to undo when the store refuses
  Result<TaskRecord> changed = *before;
  if (reauction) {
    changed = fleet_.update_task(*id, *priority, *deadline);
    moved = changed.has_value();
  }
  if (changed && *interruptible) changed = fleet_.set_interruptible(*id, **interruptible);
  auto undo = [&] {
    if (moved) (void)fleet_.update_task(*id, before->task.priority, before->task.deadline);
    if (*interruptible) (void)fleet_.set_interruptible(*id, before->task.interruptible);
  };
  if (!changed) {
    undo();
    return failed(changed.error());
  }
  if (auto saved = store_.save_task(*changed, clock_.now(), store::Sync::Durable); !saved) {
    undo();
    return failed(saved.error());
  }
  logger("api")->info("task {}: priority {}, deadline {}, interruptible {}, changed by {}{}", *id,
                      changed->task.priority, format_time(changed->task.deadline),
                      changed->task.interruptible, quote_bytes(r.client),
                      reauction ? "; auctioned again" : "");
  return ok(to_json(*changed));
}

}  // namespace roboclean::api
