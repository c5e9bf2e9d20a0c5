#include "valetudo_client/valetudo_client.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>

namespace roboclean::valetudo {
namespace {

using nlohmann::json;

std::string base64(std::string_view in) {
  std::string out(4 * ((in.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(in.data()), int(in.size()));
  out.resize(size_t(std::max(n, 0)));
  return out;
}

std::string trim_slash(std::string url) {
  while (!url.empty() && url.back() == '/')
    url.pop_back();
  return url;
}

// A short, printable excerpt of a body for an error message.
std::string excerpt(std::string_view body) {
  std::string out;
  for (char c : body.substr(0, 120))
    out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

}  // namespace

const char* to_string(Command c) {
  switch (c) {
    case Command::Start:
      return "start";
    case Command::Stop:
      return "stop";
    case Command::Pause:
      return "pause";
    case Command::Home:
      return "home";
    case Command::Zone:
      return "zone clean";
  }
  return "?";
}

Verdict command_verdict(Command c, const Attributes& a) {
  const std::string& v = a.status;
  switch (c) {
    case Command::Start:
      return v == "cleaning" ? Verdict::Applied : Verdict::NotApplied;
    case Command::Zone:
      if (v == "cleaning")
        return a.flag == "zone" || a.flag.empty() || a.flag == "none" ? Verdict::Applied
                                                                      : Verdict::NotApplied;
      return Verdict::NotApplied;
    case Command::Stop:
      return v == "idle" || v == "docked" ? Verdict::Applied : Verdict::NotApplied;
    case Command::Pause:
      return v == "paused" ? Verdict::Applied : Verdict::NotApplied;
    case Command::Home:
      return v == "returning" || v == "docked" ? Verdict::Applied : Verdict::NotApplied;
  }
  return Verdict::Unknown;
}

json zone_request(const std::vector<RobotBox>& boxes) {
  json zones = json::array();
  auto pt = [](int64_t x, int64_t y) { return json{{"x", x}, {"y", y}}; };
  for (const RobotBox& b : boxes) {
    zones.push_back({{"points",
                      {{"pA", pt(b.x0, b.y0)},
                       {"pB", pt(b.x1, b.y0)},
                       {"pC", pt(b.x1, b.y1)},
                       {"pD", pt(b.x0, b.y1)}}}});
  }
  return {{"action", "clean"}, {"zones", zones}, {"iterations", 1}};
}

ValetudoClient::ValetudoClient(RobotId id, ValetudoRobotConfig config,
                               neato::HttpTransport& transport, neato::Timeouts timeouts,
                               std::function<void(Duration)> sleep)
    : id_(id),
      config_(std::move(config)),
      transport_(transport),
      timeouts_(timeouts),
      sleep_(std::move(sleep)),
      name_(fmt::format("robot {} ({})", id, trim_slash(config_.url))),
      base_url_(trim_slash(config_.url)) {
  if (!config_.username.empty() || !config_.password.empty())
    authorization_ = "Basic " + base64(config_.username + ":" + config_.password);
}

EventSource::Request ValetudoClient::stream_request(std::string_view path) const {
  EventSource::Request r;
  r.url = base_url_ + std::string(path);
  if (!authorization_.empty()) r.headers.emplace_back("Authorization", authorization_);
  return r;
}

neato::Exchange ValetudoClient::send(std::string_view method, std::string_view path,
                                     std::string body) {
  neato::HttpRequest r;
  r.method = std::string(method);
  r.url = base_url_ + std::string(path);
  r.channel = fmt::format("valetudo:{}", id_);
  r.headers.emplace_back("Accept", "application/json");
  if (!authorization_.empty()) r.headers.emplace_back("Authorization", authorization_);
  if (!body.empty()) r.headers.emplace_back("Content-Type", "application/json");
  r.body = std::move(body);
  auto e = transport_.exchange(r);
  if (!e.result) e.result = fail(e.result.error().code, name_ + ": " + e.result.error().message);
  return e;
}

Error ValetudoClient::reply_error(const neato::HttpResponse& r, std::string_view what) const {
  const std::string head = fmt::format("{}: {}", name_, what);
  switch (r.status) {
    case 401:
      return {Errc::Rejected, head +
                                  ": the robot refused the credentials (HTTP 401); check "
                                  "username and password_credential"};
    case 404:
      return {Errc::Unsupported, head + ": not offered by this robot (HTTP 404)"};
    case 418:
      return {Errc::Rejected,
              head + ": the robot blocks this address (HTTP 418, blockExternalAccess)"};
    case 400:
      return {Errc::Invalid, fmt::format("{}: the robot called the request bad (HTTP 400): {}",
                                         head, excerpt(r.body))};
    case 500: {
      // A capability that threw, a firmware refusal included: the body is a JSON string.
      json j = json::parse(r.body, nullptr, false);
      const std::string why = j.is_string() ? j.get<std::string>() : excerpt(r.body);
      return {Errc::Rejected, fmt::format("{}: refused by the robot: {}", head, excerpt(why))};
    }
    default:
      return {r.status >= 500 ? Errc::Transport : Errc::Protocol,
              fmt::format("{}: HTTP {}: {}", head, r.status, excerpt(r.body))};
  }
}

Result<json> ValetudoClient::get_json(std::string_view path) {
  auto e = send("GET", path);
  if (!e.result) return std::unexpected(e.result.error());
  if (e.result->status != 200) return std::unexpected(reply_error(*e.result, path));
  json j = json::parse(e.result->body, nullptr, false);
  if (j.is_discarded())
    return fail(Errc::Protocol, fmt::format("{}: {}: reply is not valid JSON ({} bytes)", name_,
                                            path, e.result->body.size()));
  return j;
}

Result<RobotIdentity> ValetudoClient::identity() {
  auto j = get_json("/api/v2/robot");
  if (!j) return std::unexpected(j.error());
  if (!j->is_object()) return fail(Errc::Protocol, name_ + ": /api/v2/robot: expected an object");
  RobotIdentity id;
  if (auto m = j->find("manufacturer"); m != j->end() && m->is_string()) id.manufacturer = *m;
  if (auto m = j->find("modelName"); m != j->end() && m->is_string()) id.model = *m;
  return id;
}

Result<Attributes> ValetudoClient::attributes() {
  auto j = get_json("/api/v2/robot/state/attributes");
  if (!j) return std::unexpected(j.error());
  return parse_attributes(*j, name_);
}

Result<MapPose> ValetudoClient::map_pose() {
  auto j = get_json("/api/v2/robot/state/map");
  if (!j) return std::unexpected(j.error());
  return parse_map_pose(*j, name_);
}

Result<int32_t> ValetudoClient::zone_count() {
  {
    std::lock_guard g(mutex_);
    if (zone_count_) return *zone_count_;
  }
  auto j = get_json("/api/v2/robot/capabilities/ZoneCleaningCapability/properties");
  if (!j) return std::unexpected(j.error());
  auto n = parse_zone_count(*j, name_);
  if (!n) return n;
  std::lock_guard g(mutex_);
  zone_count_ = *n;
  return *n;
}

Result<void> ValetudoClient::locate() {
  auto e =
      send("PUT", "/api/v2/robot/capabilities/LocateCapability", json{{"action", "locate"}}.dump());
  if (!e.result) return std::unexpected(e.result.error());
  if (e.result->status != 200) return std::unexpected(reply_error(*e.result, "locate"));
  return {};
}

Result<Events> ValetudoClient::events() {
  auto j = get_json("/api/v2/events");
  if (!j) return std::unexpected(j.error());
  return parse_events(*j, name_);
}

Result<void> ValetudoClient::dismiss(const std::string& event_id) {
  // Event ids are UUIDs; anything else must not be spliced into a path.
  const bool safe = !event_id.empty() && event_id.size() <= 64 &&
                    std::all_of(event_id.begin(), event_id.end(), [](char c) {
                      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
                    });
  if (!safe)
    return fail(Errc::Protocol,
                fmt::format("{}: event id \"{}\" is not a UUID", name_, excerpt(event_id)));
  auto e =
      send("PUT", "/api/v2/events/" + event_id + "/interact", json{{"interaction", "ok"}}.dump());
  if (!e.result) return std::unexpected(e.result.error());
  if (e.result->status != 200) return std::unexpected(reply_error(*e.result, "dismiss event"));
  return {};
}

Result<void> ValetudoClient::command(Command c, const std::vector<RobotBox>& boxes) {
  const bool zone = c == Command::Zone;
  const std::string path = zone ? "/api/v2/robot/capabilities/ZoneCleaningCapability"
                                : "/api/v2/robot/capabilities/BasicControlCapability";
  const std::string body =
      zone ? zone_request(boxes).dump() : json{{"action", to_string(c)}}.dump();
  auto e = send("PUT", path, body);
  if (e.result && e.result->status == 200) return {};
  if (!e.result && !e.sent) return std::unexpected(e.result.error());  // never left: safe
  if (e.result && e.result->status != 500 && e.result->status < 502)
    return std::unexpected(reply_error(*e.result, to_string(c)));  // turned away unseen
  // Lost answer, a gateway error or a 500 (a refusal, or the firmware timing out on it): the
  // robot may have run it. Its state tells; the command is never sent again from here.
  const Error failure = e.result ? reply_error(*e.result, to_string(c)) : e.result.error();
  return settle(c, failure, !e.result && failure.code == Errc::Timeout);
}

Result<void> ValetudoClient::settle(Command c, const Error& failure, bool may_be_in_flight) {
  auto read = [&]() -> Result<Attributes> {
    Result<Attributes> now = fail(Errc::Transport, "not read");
    for (int attempt = 0; attempt < 2 && !now; ++attempt)
      now = attributes();
    return now;
  };
  auto now = read();
  Verdict v = now ? command_verdict(c, *now) : Verdict::Unknown;
  if (v == Verdict::NotApplied && may_be_in_flight && timeouts_.settle > Duration{0}) {
    sleep_(timeouts_.settle);  // a read that overtook the request proves nothing yet
    now = read();
    v = now ? command_verdict(c, *now) : Verdict::Unknown;
  }
  if (v == Verdict::Applied) {
    spdlog::info("valetudo: {}; the robot's state shows it was carried out", failure.message);
    return {};
  }
  if (v == Verdict::NotApplied)
    return fail(failure.code, failure.message + "; the robot's state shows it was not carried out");
  return fail(failure.code, failure.message + "; the robot's state could not be read to check: " +
                                now.error().message);
}

}  // namespace roboclean::valetudo
