#include "daemon/api/speech_executor.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "speech/language/parser.hpp"

namespace roboclean::api {

using speech::ControlKind;
using speech::Intent;
using speech::IntentKind;

namespace {

const char* verb(ControlKind k) {
  switch (k) {
    case ControlKind::Pause:
      return "pause";
    case ControlKind::Resume:
      return "resume";
    case ControlKind::Stop:
      return "stop";
    case ControlKind::SendHome:
      return "send home";
  }
  return "?";
}

const char* done(ControlKind k) {
  switch (k) {
    case ControlKind::Pause:
      return "paused";
    case ControlKind::Resume:
      return "resumed";
    case ControlKind::Stop:
      return "stopped";
    case ControlKind::SendHome:
      return "sent home";
  }
  return "?";
}

SpeechOutcome outcome(const Intent& i, std::string action, std::string reply) {
  SpeechOutcome o;
  o.intent = i;
  o.action = std::move(action);
  o.reply = std::move(reply);
  return o;
}

std::string list_words(const std::vector<std::string>& items, std::string_view last = "and") {
  if (items.empty()) return "";
  if (items.size() == 1) return items[0];
  return fmt::format("{} {} {}", fmt::join(items.begin(), items.end() - 1, ", "), last,
                     items.back());
}

}  // namespace

SpeechExecutor::SpeechExecutor(Clock& clock, FleetControl& fleet, store::Store& store,
                               TaskIntakePort& intake, RobotControlPort& robots,
                               std::function<Result<void>(TaskId)> cancel)
    : clock_(clock),
      fleet_(fleet),
      store_(store),
      intake_(intake),
      robots_(&robots),
      cancel_(std::move(cancel)) {}

std::string SpeechExecutor::zone_name(ZoneId id) const {
  for (const auto& z : zones_)
    if (z.id == id) return z.name;
  return fmt::format("zone {}", id);
}

SpeechOutcome SpeechExecutor::handle(std::string_view text, const SpeechSource& source,
                                     Duration default_deadline) {
  speech::ParseContext ctx;
  zones_ = fleet_.zones();
  ctx.zones = zones_;
  for (const auto& r : fleet_.robots())
    ctx.robots.push_back({r.id, r.name});
  ctx.now = clock_.now();
  ctx.here_zone = source.zone;
  ctx.here_robot = source.robot;
  Intent i = speech::parse_command(text, ctx);

  // A confirmation waits for the next thing this speaker says, and no longer than the timeout.
  std::optional<Pending> pending;
  if (auto it = pending_.find(source.session); it != pending_.end()) {
    if (it->second.expires > clock_.steady_now()) pending = it->second;
    pending_.erase(it);
  }
  std::erase_if(pending_, [&](const auto& p) { return p.second.expires <= clock_.steady_now(); });

  switch (i.kind) {
    case IntentKind::Clean:
      return clean(i, text, source, default_deadline);
    case IntentKind::Negated: {
      std::vector<std::string> names;
      for (ZoneId z : i.zones)
        names.push_back(zone_name(z));
      return outcome(i, "none",
                     names.empty() ? "OK, nothing changes."
                                   : fmt::format("OK, I will not clean {}.", list_words(names)));
    }
    case IntentKind::Cancel:
      return cancel(i);
    case IntentKind::Query:
      return answer(i);
    case IntentKind::Control:
      return control(i, source);
    case IntentKind::Confirm:
      if (!pending) return outcome(i, "none", "There is nothing to confirm.");
      {
        SpeechOutcome o = run_control(pending->intent, source);
        o.action = o.errors.empty() ? "confirmed" : o.action;
        return o;
      }
    case IntentKind::Deny:
      return pending ? outcome(i, "dropped", "OK, nothing changes.") : outcome(i, "none", "OK.");
    case IntentKind::Help:
      return outcome(i, "none",
                     "Say for example: clean line two urgently; where is robot one; pause robot "
                     "two; what is left to clean.");
    case IntentKind::NotUnderstood:
      break;
  }
  std::string reply = "Sorry, I did not get that";
  if (!i.reason.empty()) reply += ": " + i.reason;
  reply += ".";
  if (!i.suggestions.empty())
    reply += fmt::format(" Did you mean {}?", list_words(i.suggestions, "or"));
  return outcome(i, "none", reply);
}

SpeechOutcome SpeechExecutor::clean(const Intent& i, std::string_view text, const SpeechSource& s,
                                    Duration default_deadline) {
  SpeechOutcome o = outcome(i, "tasks_added", "");
  std::vector<std::string> said;
  for (ZoneId z : i.zones) {
    TaskRequest req;
    req.zone = z;
    req.deadline = i.deadline.value_or(clock_.now() + default_deadline);
    req.priority = i.priority.value_or(kSpeechPriority);
    req.origin = TaskOrigin::Speech;
    req.robot = i.robot;
    req.note = fmt::format("said \"{}\"", text.substr(0, 200));
    if (!s.actor.empty()) req.note += " by " + s.actor;
    auto t = intake_.submit(req);
    if (!t) {
      o.errors.push_back(fmt::format("{}: {}", zone_name(z), t.error().message));
      continue;
    }
    said.push_back(fmt::format("{} (task {})", zone_name(z), t->task.id));
    o.tasks.push_back(*t);
  }
  if (o.tasks.empty()) {
    o.action = "none";
    o.reply = fmt::format("Sorry, no task was added: {}.", list_words(o.errors));
    return o;
  }
  std::string how;
  if (i.priority == 0) how += " urgently";
  if (i.robot) how += fmt::format(" with robot {}", *i.robot);
  if (i.deadline) how += fmt::format(" by {}", format_clock(*i.deadline));
  o.reply = fmt::format("Cleaning {}{}.", list_words(said), how);
  if (!o.errors.empty()) o.reply += fmt::format(" Not added: {}.", list_words(o.errors));
  return o;
}

SpeechOutcome SpeechExecutor::cancel(const Intent& i) {
  SpeechOutcome o = outcome(i, "tasks_cancelled", "");
  std::vector<TaskId> ids;
  if (i.task) ids.push_back(*i.task);
  for (const auto& t : fleet_.tasks()) {
    if (is_final(t.task.state)) continue;
    if (std::find(i.zones.begin(), i.zones.end(), t.task.zone) != i.zones.end())
      ids.push_back(t.task.id);
  }
  if (ids.empty()) {
    std::vector<std::string> names;
    for (ZoneId z : i.zones)
      names.push_back(zone_name(z));
    return outcome(i, "none", fmt::format("There is no open task in {}.", list_words(names)));
  }
  std::vector<std::string> said;
  for (TaskId id : ids) {
    if (auto c = cancel_(id); !c) {
      o.errors.push_back(fmt::format("task {}: {}", id, c.error().message));
    } else {
      o.cancelled.push_back(id);
      said.push_back(fmt::format("task {}", id));
    }
  }
  if (o.cancelled.empty()) {
    o.action = "none";
    o.reply = fmt::format("Nothing was cancelled: {}.", list_words(o.errors));
  } else {
    o.reply = fmt::format("Cancelled {}.", list_words(said));
    if (!o.errors.empty()) o.reply += fmt::format(" Not cancelled: {}.", list_words(o.errors));
  }
  return o;
}

SpeechOutcome SpeechExecutor::control(const Intent& i, const SpeechSource& s) {
  if (i.team) {
    pending_[s.session] = Pending{i, clock_.steady_now() + confirm_timeout_};
    return outcome(i, "confirm_needed",
                   fmt::format("{} every robot? Say yes to confirm.",
                               std::string(1, char(std::toupper(verb(i.control)[0]))) +
                                   (verb(i.control) + 1)));
  }
  return run_control(i, s);
}

SpeechOutcome SpeechExecutor::run_control(const Intent& i, const SpeechSource& s) {
  SpeechOutcome o = outcome(i, "robot_command", "");
  std::vector<RobotId> targets;
  if (i.robot) {
    targets.push_back(*i.robot);
  } else {
    for (const auto& r : fleet_.robots())
      targets.push_back(r.id);
  }
  std::vector<std::string> ok;
  std::string actor = s.actor.empty() ? "speech" : "speech " + s.actor;
  for (RobotId r : targets) {
    if (auto c = robots_->command(r, speech::to_string(i.control), actor); !c) {
      o.errors.push_back(fmt::format("robot {}: {}", r, c.error().message));
    } else {
      ok.push_back(fmt::format("robot {}", r));
    }
  }
  if (ok.empty()) {
    o.action = "none";
    o.reply = targets.empty() ? "There is no robot to command."
                              : fmt::format("Sorry, {}.", list_words(o.errors));
    return o;
  }
  o.reply = i.team && o.errors.empty()
                ? fmt::format("All {} robots {}.", ok.size(), done(i.control))
                : fmt::format("{} {}.", list_words(ok), done(i.control));
  o.reply[0] = char(std::toupper(o.reply[0]));
  if (!o.errors.empty())
    o.reply += fmt::format(" Not {}: {}.", done(i.control), list_words(o.errors));
  return o;
}

SpeechOutcome SpeechExecutor::answer(const Intent& i) {
  std::vector<store::AllergenAlert> alerts;
  if (i.query == speech::QueryKind::Alerts || i.query == speech::QueryKind::Team) {
    if (auto a = store_.alerts(true, 100)) alerts = std::move(*a);
  }
  return outcome(i, "answered", answer_query(i, fleet_.robots(), fleet_.tasks(), zones_, alerts));
}

}  // namespace roboclean::api
