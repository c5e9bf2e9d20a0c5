// The robots: what each one is doing, and the operator's commands to one of them.
#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "base/logging.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/api/handler_support.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"

namespace roboclean::api {

using nlohmann::json;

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

// POST /api/v1/robots/{id}/commands {"command": "pause", "by": "shift lead A. Jones"}: the
// answer waits for the robot's (or the backend's) reply. Every command is logged and kept in
// the event log with who gave it: the name given, and the client it came from.
ApiReply Controller::command_robot(const ApiRequest& r) {
  ApiReply reply;
  auto id = id_param(r, reply);
  if (!id) return reply;
  auto body = object_body(r, {"command", "by"}, reply);
  if (!body) return reply;
  auto c = body->find("command");
  std::optional<RobotCommand> command;
  if (c != body->end() && c->is_string()) command = robot_command_from(c->get<std::string>());
  if (!command) {
    return error_reply(400,
                       "command: must be one of pause, resume, stop, send_to_base, find_me, "
                       "out_of_service, return_to_service, bin_emptied");
  }
  std::string actor = r.client;
  if (auto by = body->find("by"); by != body->end()) {
    if (!by->is_string() || by->get<std::string>().empty() || by->get<std::string>().size() > 100)
      return error_reply(400, "by: must be a name of 1 to 100 characters");
    actor = fmt::format("{} ({})", by->get<std::string>(), r.client);
  }
  const RobotId robot = *id;
  const char* name = to_string(*command);
  reply.later = [this, robot, command = *command, name, actor](ApiReply::Deliver deliver) {
    fleet_.command_robot(
        robot, command, actor,
        [this, robot, command, name, actor, deliver = std::move(deliver)](Result<void> done) {
          record_command(robot, command, actor, done);
          if (!done) return deliver(failed(done.error()));
          json out{{"robot", robot}, {"command", name}, {"by", actor}, {"ok", true}};
          for (const auto& v : fleet_.robots()) {
            if (v.id == robot) out["robot_state"] = to_json(v);
          }
          deliver(ok(out));
        });
  };
  return reply;
}

void Controller::record_command(RobotId robot, RobotCommand command, const std::string& actor,
                                const Result<void>& result) {
  json record{{"robot", robot},
              {"command", to_string(command)},
              {"by", actor},
              {"ok", result.has_value()},
              {"error", result ? "" : result.error().message}};
  std::string text = safe_dump(record);
  logger("api")->info("robot {}: {} by {}: {}", robot, to_string(command), quote_bytes(actor),
                      result ? "done" : quote_bytes(result.error().message));
  if (auto stored = store_.append_event(clock_.now(), "robot_command", text); !stored)
    logger("api")->error("event log: {}", stored.error().message);
  if (result) keep_service_state(robot, command, actor);
  if (hub_ != nullptr) hub_->publish("robot_command", text);
}

// Out of service is kept in the store, so that robocleand puts the robot out again at start.
void Controller::keep_service_state(RobotId robot, RobotCommand command, const std::string& actor) {
  Result<void> kept;
  if (command == RobotCommand::OutOfService) {
    kept = store_.mark_out_of_service({robot, actor, clock_.now()});
  } else if (command == RobotCommand::ReturnToService) {
    kept = store_.clear_out_of_service(robot);
  }
  if (!kept) {
    logger("api")->error("robot {}: {} is not kept for the next start: {}", robot,
                         to_string(command), kept.error().message);
  }
}

Result<void> FleetRobotControl::command(int64_t robot, std::string_view name,
                                        std::string_view actor) {
  auto command = robot_command_from(name);
  if (!command) return fail(Errc::Invalid, fmt::format("no robot command \"{}\"", name));
  auto robots = fleet_.robots();
  if (std::none_of(robots.begin(), robots.end(), [&](const RobotView& v) { return v.id == robot; }))
    return fail(Errc::NotFound, fmt::format("robot {}: no such robot", robot));
  fleet_.command_robot(RobotId(robot), *command, std::string(actor),
                       [this, robot, command = *command, who = std::string(actor)](Result<void> r) {
                         if (outcome_) outcome_(RobotId(robot), command, who, r);
                       });
  return {};
}

}  // namespace roboclean::api
