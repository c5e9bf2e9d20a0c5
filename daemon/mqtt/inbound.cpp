#include "daemon/mqtt/inbound.hpp"

#include <fmt/format.h>

#include <charconv>
#include <nlohmann/json.hpp>
#include <string_view>

#include "daemon/api/safe_text.hpp"

namespace roboclean::mqtt_bridge {

using nlohmann::json;

namespace {

constexpr char kHaClient[] = "mqtt:homeassistant";
constexpr char kClient[] = "mqtt";

Inbound invalid(std::string why, Inbound in = {}) {
  in.kind = Inbound::Kind::Invalid;
  in.error = std::move(why);
  return in;
}

std::optional<int64_t> positive_id(std::string_view s) {
  int64_t v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v < 0) return std::nullopt;
  return v;
}

// "a/b/c" relative to @p root split at '/', or empty when @p topic is not under it.
std::vector<std::string_view> levels_under(std::string_view topic, std::string_view root) {
  std::vector<std::string_view> out;
  if (root.empty() || !topic.starts_with(root) || topic.size() <= root.size() + 1 ||
      topic[root.size()] != '/') {
    return out;
  }
  std::string_view rest = topic.substr(root.size() + 1);
  while (true) {
    auto slash = rest.find('/');
    out.push_back(rest.substr(0, slash));
    if (slash == std::string_view::npos) break;
    rest = rest.substr(slash + 1);
  }
  return out;
}

// A JSON object payload (an empty one is {}), with "reply_to" taken out into @p in.
std::optional<json> object_payload(const Topics& t, const mqtt::InMessage& m, Inbound& in) {
  std::string_view text = m.payload;
  json body = json::object();
  if (!text.empty()) {
    body = json::parse(text, nullptr, false);
    if (body.is_discarded() || !body.is_object()) {
      in = invalid("payload: not a JSON object", std::move(in));
      return std::nullopt;
    }
  }
  if (auto r = body.find("reply_to"); r != body.end()) {
    if (!r->is_string() || !is_reply_topic(r->get<std::string>(), t.root, t.discovery)) {
      in = invalid("reply_to: not a topic replies may go to (no wildcards; not under " + t.root +
                       " but " + t.root + "/replies/...)",
                   std::move(in));
      return std::nullopt;
    }
    if (in.reply_to.empty()) in.reply_to = r->get<std::string>();
    body.erase(r);
  }
  return body;
}

Inbound ha_command(int64_t robot, std::string_view payload, Inbound in) {
  in.id = robot;
  in.client = kHaClient;
  static constexpr std::pair<std::string_view, std::string_view> kMap[] = {
      {"pause", "pause"},
      {"stop", "stop"},
      {"return_to_base", "send_to_base"},
      {"locate", "find_me"},
      {"clean_spot", ""}};
  if (payload == "start") {
    in.kind = Inbound::Kind::RobotStart;
    return in;
  }
  for (auto [ha, ours] : kMap) {
    if (payload != ha) continue;
    if (ours.empty()) return invalid("clean_spot: not supported (zones only)", std::move(in));
    in.kind = Inbound::Kind::RobotCommand;
    in.body = json{{"command", ours}}.dump();
    return in;
  }
  return invalid(fmt::format("\"{}\": not a vacuum command (start, pause, stop, return_to_base, "
                             "locate)",
                             api::quote_bytes(payload)),
                 std::move(in));
}

// HA's send_command: {"command": "clean_zone", "zone": 3} (params become keys), or a bare
// "clean_zone 3" string.
Inbound send_command(const Topics& t, int64_t robot, const mqtt::InMessage& m, Inbound in) {
  in.id = robot;
  in.client = kHaClient;
  json zone;
  if (!m.payload.empty() && m.payload.front() == '{') {
    auto body = object_payload(t, m, in);
    if (!body) return in;
    if (body->value("command", json()) != "clean_zone") {
      return invalid("command: only \"clean_zone\" (with \"zone\": an id or a name)",
                     std::move(in));
    }
    zone = body->value("zone", json());
  } else if (m.payload.starts_with("clean_zone ")) {
    std::string_view rest = std::string_view(m.payload).substr(11);
    if (auto id = positive_id(rest)) {
      zone = *id;
    } else {
      zone = std::string(rest);
    }
  } else {
    return invalid("payload: {\"command\": \"clean_zone\", \"zone\": ...} or \"clean_zone ZONE\"",
                   std::move(in));
  }
  if (!zone.is_number_integer() && !zone.is_string()) {
    return invalid("zone: required, a zone id or name", std::move(in));
  }
  in.kind = Inbound::Kind::TaskRequest;
  in.body = json{{"zone", zone}, {"robot", robot}}.dump();
  return in;
}

Inbound json_request(const Topics& t, const mqtt::InMessage& m, Inbound::Kind kind, int64_t id,
                     Inbound in) {
  in.id = id;
  in.client = kClient;
  auto body = object_payload(t, m, in);
  if (!body) return in;
  in.kind = kind;
  in.body = body->dump();
  return in;
}

Inbound ours(const Topics& t, const mqtt::InMessage& m, const std::vector<std::string_view>& lv,
             Inbound in) {
  using K = Inbound::Kind;
  const size_t n = lv.size();
  if (n == 2 && lv[0] == "tasks" && lv[1] == "request") {
    return json_request(t, m, K::TaskRequest, 0, std::move(in));
  }
  if (n == 3 && lv[0] == "zones" && lv[2] == "clean") {
    auto zone = positive_id(lv[1]);
    if (!zone) return invalid("topic: the zone is not a number", std::move(in));
    if (m.payload != "PRESS") return invalid("payload: a zone button sends PRESS", std::move(in));
    in.kind = K::TaskRequest;
    in.client = kHaClient;
    in.body = json{{"zone", *zone}}.dump();
    return in;
  }
  if (n == 3 && lv[0] == "alerts" && lv[2] == "acknowledge") {
    auto id = positive_id(lv[1]);
    if (!id) return invalid("topic: the alert is not a number", std::move(in));
    return json_request(t, m, K::AlertAcknowledge, *id, std::move(in));
  }
  if (n >= 3 && lv[0] == "robots") {
    auto robot = positive_id(lv[1]);
    bool command = (n == 3 && lv[2] == "command") ||
                   (n == 4 && lv[2] == "ha" && (lv[3] == "command" || lv[3] == "send_command"));
    if (!command) return in;  // robot state, echoed back to us
    if (!robot) return invalid("topic: the robot is not a number", std::move(in));
    if (n == 3) return json_request(t, m, K::RobotCommand, *robot, std::move(in));
    if (lv[3] == "command") return ha_command(*robot, m.payload, std::move(in));
    return send_command(t, *robot, m, std::move(in));
  }
  return in;
}

}  // namespace

Inbound parse_inbound(const Topics& t, const mqtt::InMessage& m) {
  Inbound in;
  if (!t.discovery.empty() && m.topic == t.ha_status()) {
    in.kind = Inbound::Kind::HaStatus;
    in.online = m.payload == "online";
    return in;
  }
  if (auto lv = levels_under(m.topic, t.discovery); lv.size() == 3 && lv[2] == "config") {
    if (lv[1].starts_with(t.unique_prefix()) && m.retained && !m.payload.empty()) {
      in.kind = Inbound::Kind::RetainedConfig;
      in.component = std::string(lv[0]);
      in.object_id = std::string(lv[1]);
    }
    return in;
  }
  auto lv = levels_under(m.topic, t.root);
  if (lv.empty()) return in;
  if (m.retained) return in;  // a command must never be replayed: retained ones are ignored
  if (!m.response_topic.empty()) {
    if (!is_reply_topic(m.response_topic, t.root, t.discovery)) {
      return invalid("response topic: not a topic replies may go to");
    }
    in.reply_to = m.response_topic;
    in.correlation = m.correlation;
  }
  if (m.payload.size() > kMaxPayload) {
    return invalid(fmt::format("payload: {} bytes, at most {}", m.payload.size(), kMaxPayload),
                   std::move(in));
  }
  if (!api::is_valid_utf8(m.payload)) return invalid("payload: not UTF-8", std::move(in));
  return ours(t, m, lv, std::move(in));
}

}  // namespace roboclean::mqtt_bridge
