#include "neato_client/nucleo_client.hpp"

#include <fmt/format.h>

#include "neato_client/signing.hpp"

namespace roboclean::neato {

using nlohmann::json;

std::string nucleo_body(std::string_view cmd, const json& params) {
  json body = {{"reqId", "1"}, {"cmd", cmd}};
  if (!params.is_null()) body["params"] = params;
  return body.dump();
}

HttpRequest nucleo_request(const NeatoRobot& robot, std::string_view vendor, std::string_view body,
                           std::string_view date) {
  HttpRequest r;
  r.method = "POST";
  r.url = join_url(robot.nucleo_url,
                   fmt::format("vendors/{}/robots/{}/messages", vendor, robot.serial));
  r.body = std::string(body);
  r.channel = "nucleo:" + robot.serial;
  r.headers = {{"Accept", "application/vnd.neato.nucleo.v1"},
               {"Content-Type", "application/json"},
               {"Date", std::string(date)},
               {"Authorization",
                "NEATOAPP " + nucleo_signature(robot.serial, date, body, robot.secret_key)}};
  return r;
}

NucleoClient::NucleoClient(const NeatoBackendConfig& config, HttpTransport& transport,
                           Environment& env)
    : config_(config), transport_(transport), env_(env) {}

Result<json> NucleoClient::send(const NeatoRobot& robot, std::string_view cmd, const json& params,
                                Idempotency idempotency, bool* ambiguous) {
  const std::string body = nucleo_body(cmd, params);
  const std::string who = fmt::format("robot {} ({})", robot.serial, cmd);
  Exchange e = exchange_with_retry(
      transport_,
      [&] { return nucleo_request(robot, config_.vendor, body, http_date(env_.now())); },
      config_.retry, env_, {&hold_off_, idempotency});
  // From here on a failure is "maybe run" unless the robot's answer says otherwise.
  auto unclear = [&](Error error) {
    if (ambiguous != nullptr) *ambiguous = true;
    return std::unexpected(std::move(error));
  };
  auto& r = e.result;
  if (!r) {
    Error error{r.error().code, who + ": " + r.error().message};
    if (e.sent) return unclear(std::move(error));
    return std::unexpected(std::move(error));
  }
  const bool is_json = r->header("content-type").find("json") != std::string::npos;
  json reply = is_json ? json::parse(r->body, nullptr, false) : json();
  if (r->status == 404) {
    // Offline, wrong region, changed secret key or a bad signature: the cloud cannot tell apart.
    std::string message =
        reply.is_object() && reply.contains("message") && reply["message"].is_string()
            ? reply["message"].get<std::string>()
            : "HTTP 404";
    return fail(Errc::Offline, fmt::format("{}: offline ({})", who, message));
  }
  if (r->status == 429)  // the cloud turned it away unseen
    return fail(Errc::Transport,
                fmt::format("{}: Nucleo answered HTTP 429 (too many requests)", who));
  if (r->status >= 500)
    return unclear({Errc::Transport, fmt::format("{}: Nucleo answered HTTP {}", who, r->status)});
  if (r->status != 200)
    return fail(Errc::Protocol, fmt::format("{}: Nucleo answered HTTP {}", who, r->status));
  if (!is_json)
    return unclear({Errc::Protocol, fmt::format("{}: reply has content type '{}', expected JSON",
                                                who, r->header("content-type"))});
  if (reply.is_discarded())
    return unclear({Errc::Protocol,
                    fmt::format("{}: reply is not valid JSON ({} bytes)", who, r->body.size())});
  if (!reply.is_object()) return unclear({Errc::Protocol, who + ": reply is not a JSON object"});
  auto it = reply.find("result");
  if (it == reply.end() || !it->is_string())
    return unclear({Errc::Protocol, who + ": reply has no 'result' string"});
  // Neato's advice: for commands, look only at result; error may say ui_alert_invalid anyway.
  const std::string result = it->get_ref<const std::string&>();
  if (result == "ok") return reply;
  if (result == "not_on_charge_base")
    return fail(Errc::NotOnBase, who + ": the robot must be on its charge base");
  if (result == "command_rejected" || result == "not_idle")
    return fail(Errc::Rejected,
                fmt::format("{}: refused in the robot's present state ({})", who, result));
  if (result == "command_not_found")
    return fail(Errc::Unsupported, who + ": the robot's firmware does not know this command");
  if (result == "not_found") return fail(Errc::NotFound, who + ": map or boundary not found");
  return fail(Errc::Protocol, fmt::format("{}: robot answered '{}'", who, result));
}

}  // namespace roboclean::neato
