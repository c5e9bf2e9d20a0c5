// POST /api/v1/speech: a sentence in the command language, carried out; the reply says what was
// done, in words (to show or speak) and as the action taken.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "daemon/api/controller.hpp"
#include "daemon/api/json.hpp"
#include "daemon/api/safe_text.hpp"
#include "speech/language/intent.hpp"

namespace roboclean::api {

using nlohmann::json;

SpeechExecutor& Controller::speech_executor() {
  if (!speech_) {
    speech_ = std::make_unique<SpeechExecutor>(
        clock_, fleet_, store_, intake_, *robot_control_, [this](TaskId id) -> Result<void> {
          ApiRequest r;
          r.params["id"] = std::to_string(id);
          ApiReply reply = cancel_task(r);
          if (reply.status == 200) return {};
          json body = json::parse(reply.body, nullptr, false);
          std::string why = body.is_object() && body.contains("error") && body["error"].is_string()
                                ? body["error"].get<std::string>()
                                : fmt::format("status {}", reply.status);
          return fail(Errc::Rejected, why);
        });
  }
  return *speech_;
}

void Controller::set_robot_control(RobotControlPort& robots) {
  robot_control_ = &robots;
  speech_executor().set_robot_control(robots);
}

SpeechOutcome Controller::say(std::string_view text, const SpeechSource& source) {
  return speech_executor().handle(text, source, default_deadline_);
}

ApiReply Controller::speech(const ApiRequest& r) {
  json body = json::parse(r.body, nullptr, false);
  if (body.is_discarded() || !body.is_object())
    return error_reply(400, "body: must be a JSON object");
  for (const auto& [key, value] : body.items()) {
    if (key != "phrase" && key != "session")
      return error_reply(400, fmt::format("{}: unknown field (phrase, session)", key));
  }
  auto phrase = body.find("phrase");
  if (phrase == body.end() || !phrase->is_string() || phrase->get<std::string>().empty()) {
    return error_reply(400, "phrase: required, what the person said");
  }
  if (phrase->get<std::string>().size() > 2000) return error_reply(400, "phrase: too long");
  SpeechSource source;
  source.actor = r.client;
  source.session = "api:" + r.client;
  if (auto s = body.find("session"); s != body.end()) {
    if (!s->is_string() || s->get<std::string>().size() > 200)
      return error_reply(400, "session: must be a string of at most 200 bytes");
    source.session = "api:" + s->get<std::string>();
  }
  SpeechOutcome o = say(phrase->get<std::string>(), source);
  json tasks = json::array();
  for (const auto& t : o.tasks)
    tasks.push_back(to_json(t));
  json out = {{"reply", o.reply},
              {"action", o.action},
              {"understood", o.intent.kind != speech::IntentKind::NotUnderstood},
              {"intent", speech::describe(o.intent)},
              {"tasks", tasks},
              {"cancelled", o.cancelled},
              {"errors", o.errors}};
  if (!o.intent.suggestions.empty()) out["suggestions"] = o.intent.suggestions;
  return {o.tasks.empty() ? 200 : 201, safe_dump(out)};
}

}  // namespace roboclean::api
