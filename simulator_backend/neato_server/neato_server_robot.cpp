// The Nucleo half of NeatoServer: signature check, commands, state replies, boundaries.
#include <cmath>
#include <future>
#include <regex>

#include "simulator_backend/neato_server/neato_server.hpp"

namespace roboclean::sim {

using nlohmann::json;

namespace {

const json kOffline = {{"message", "Could not find robot_serial for specified vendor_name"}};

const json kServices = {{"findMe", "basic-1"},         {"generalInfo", "basic-1"},
                        {"houseCleaning", "basic-4"},  {"IECTest", "advanced-1"},
                        {"manualCleaning", "basic-1"}, {"maps", "basic-2"},
                        {"preferences", "basic-2"},    {"schedule", "basic-2"},
                        {"softwareUpdate", "basic-1"}, {"spotCleaning", "basic-3"}};

bool valid_date(const std::string& d) {
  static const std::regex re(
      "^(Mon|Tue|Wed|Thu|Fri|Sat|Sun), [0-9]{2} (Jan|Feb|Mar|Apr|May|Jun|Jul|Aug|Sep|Oct|Nov|Dec) "
      "[0-9]{4} [0-9]{2}:[0-9]{2}:[0-9]{2} GMT$");
  return std::regex_match(d, re);
}

bool equal_nocase(const std::string& a, const std::string& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

const char* result_for(const Error& e) {
  switch (e.code) {
    case Errc::NotOnBase:
      return "not_on_charge_base";
    case Errc::Rejected:
      return "command_rejected";
    case Errc::NotFound:
      return "not_found";
    default:
      return "ko";
  }
}

}  // namespace

std::optional<Rect> rect_from_vertices(const json& vertices, const Grid& grid) {
  if (!vertices.is_array() || vertices.size() < 3) return std::nullopt;
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const auto& v : vertices) {
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      return std::nullopt;
    x0 = std::min(x0, v[0].get<double>());
    x1 = std::max(x1, v[0].get<double>());
    y0 = std::min(y0, v[1].get<double>());
    y1 = std::max(y1, v[1].get<double>());
  }
  Rect r{int32_t(std::lround(x0 * grid.width())), int32_t(std::lround(y0 * grid.height())),
         int32_t(std::lround(x1 * grid.width())), int32_t(std::lround(y1 * grid.height()))};
  if (r.area() <= 0) return std::nullopt;
  return r;
}

NeatoServer::Reply NeatoServer::nucleo(const httplib::Request& req, const std::string& vendor,
                                       const std::string& serial) {
  auto robot = std::find_if(robots_.begin(), robots_.end(),
                            [&](const auto& r) { return r.serial == serial; });
  if (vendor != options_.vendor || robot == robots_.end()) return {404, kOffline};
  const std::string date =
      req.has_header("Date") ? req.get_header_value("Date") : req.get_header_value("X-Date");
  if (!valid_date(date)) return {400, {{"message", "Bad Request"}}};
  std::string lower = serial;
  for (char& c : lower)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  const std::string want = hmac_hex(robot->secret_key, lower + "\n" + date + "\n" + req.body);
  const std::string auth = req.get_header_value("Authorization");
  // The cloud answers a bad signature exactly like an unknown robot.
  if (!auth.starts_with("NEATOAPP ") || !equal_nocase(auth.substr(9), want)) return {404, kOffline};
  const RobotId id = robot->id;
  if (!on_loop([this, id] { return backend_.world().online(id); })) return {404, kOffline};
  json msg = json::parse(req.body, nullptr, false);
  if (!msg.is_object() || !msg.contains("cmd") || !msg["cmd"].is_string())
    return {200, {{"version", 1}, {"reqId", "1"}, {"result", "invalid_json"}}};
  return command(*robot, msg);
}

json NeatoServer::state_json(RobotId id, const RobotStatus& s, const std::string& result) {
  json cleaning = {{"category", 2},       {"mode", 2},      {"modifier", 1},
                   {"navigationMode", 1}, {"spotWidth", 0}, {"spotHeight", 0}};
  if (s.zone) {
    std::lock_guard g(mutex_);
    for (const auto& [b, z] : boundaries_[id])
      if (z.id == *s.zone)
        cleaning.update({{"category", 4},
                         {"mapId", options_.map_id},
                         {"boundary", {{"id", b["id"]}, {"name", b["name"]}}}});
  }
  return {{"version", 1},
          {"reqId", "1"},
          {"result", result},
          {"data", json::object()},
          {"error", s.error.empty() ? json(nullptr) : json(s.error)},
          {"alert", s.alert.empty() ? json(nullptr) : json(s.alert)},
          {"state", int(s.state)},
          {"action", int(s.action)},
          {"cleaning", cleaning},
          {"details",
           {{"isCharging", s.charging},
            {"isDocked", s.docked},
            {"isScheduleEnabled", false},
            {"dockHasBeenSeen", !s.docked},
            {"charge", s.charge}}},
          {"availableCommands",
           {{"start", s.commands.start},
            {"stop", s.commands.stop},
            {"pause", s.commands.pause},
            {"resume", s.commands.resume},
            {"goToBase", s.commands.go_to_base}}},
          {"availableServices", kServices},
          {"meta", {{"modelName", "BotVacD7Connected"}, {"firmware", "4.5.3-189"}}}};
}

json NeatoServer::boundaries(RobotId id) {
  std::lock_guard g(mutex_);
  json list = json::array();
  for (const auto& [b, z] : boundaries_[id])
    list.push_back(b);
  return list;
}

const Zone* NeatoServer::zone_for_boundary(RobotId id, const std::string& boundary_id) {
  std::lock_guard g(mutex_);
  for (const auto& [b, z] : boundaries_[id])
    if (b.value("id", "") == boundary_id) return &z;
  return nullptr;
}

void NeatoServer::set_boundaries(RobotId id, const json& list) {
  const Grid& grid = backend_.world().grid();  // immutable after construction
  std::lock_guard g(mutex_);
  auto& current = boundaries_[id];
  std::vector<std::pair<json, Zone>> next;
  for (json b : list) {
    if (!b.is_object()) continue;
    const std::string bid = b.value("id", "");
    auto old = std::find_if(current.begin(), current.end(),
                            [&](const auto& p) { return p.first.value("id", "") == bid; });
    Zone zone{0, b.value("name", ""), {}, {}};
    if (old != current.end() && !bid.empty()) {
      zone = old->second;
    } else {
      char id_text[40];
      zone.id = next_zone_id_++;
      std::snprintf(id_text, sizeof id_text, "00000000-0000-4000-9000-%012lld", (long long)zone.id);
      b["id"] = id_text;
    }
    if (b.value("type", "") == "polygon") {
      if (auto r = rect_from_vertices(b.value("vertices", json()), grid)) zone.rect = *r;
    }
    next.emplace_back(std::move(b), std::move(zone));
  }
  current = std::move(next);
}

NeatoServer::Reply NeatoServer::command(const SimRobotCredentials& robot, const json& msg) {
  const RobotId id = robot.id;
  const std::string cmd = msg["cmd"];
  const json params = msg.value("params", json::object());
  const json ok = {{"version", 1},
                   {"reqId", msg.value("reqId", json("1"))},
                   {"result", "ok"},
                   {"data", json::object()}};
  auto with_state = [&](Result<void> r) -> Reply {
    if (r && cmd != "getRobotState") {
      std::lock_guard g(mutex_);
      ++applied_[{id, cmd}];
    }
    auto s = on_loop([&] { return backend_.world().status(id); });
    if (!s) return {404, kOffline};
    return {200, state_json(id, *s, r ? "ok" : result_for(r.error()))};
  };
  if (cmd == "getRobotState") return with_state({});
  if (cmd == "findMe" || cmd == "dismissCurrentAlert") {
    // The simulated robot stands for the real one: someone emptied the bin before dismissing.
    auto r = on_loop([&] {
      return cmd == "findMe" ? backend_.world().find_me(id) : backend_.world().empty_bin(id);
    });
    if (!r) return {404, kOffline};
    return {200, ok};
  }
  if (cmd == "stopCleaning") return with_state(on_loop([&] { return backend_.world().stop(id); }));
  if (cmd == "pauseCleaning")
    return with_state(on_loop([&] { return backend_.world().pause(id); }));
  if (cmd == "resumeCleaning")
    return with_state(on_loop([&] { return backend_.world().resume(id); }));
  if (cmd == "sendToBase")
    return with_state(on_loop([&] { return backend_.world().send_to_base(id); }));
  if (cmd == "getMapBoundaries" || cmd == "setMapBoundaries") {
    if (params.value("mapId", "") != options_.map_id)
      return {200, {{"version", 1}, {"reqId", "1"}, {"result", "not_found"}}};
    if (cmd == "setMapBoundaries") {
      if (!params.contains("boundaries") || !params["boundaries"].is_array())
        return {200, {{"version", 1}, {"reqId", "1"}, {"result", "bad_request"}}};
      set_boundaries(id, params["boundaries"]);
    }
    json reply = ok;
    reply["data"] = {{"boundaries", boundaries(id)}};
    return {200, reply};
  }
  if (cmd == "startCleaning") {
    const int category = params.value("category", 2);
    if (category == 4) {
      std::string bid = params.value("boundaryId", "");
      if (bid.empty() && params.contains("boundaryIds") && params["boundaryIds"].is_array() &&
          !params["boundaryIds"].empty() && params["boundaryIds"][0].is_string())
        bid = params["boundaryIds"][0];
      const Zone* zone = zone_for_boundary(id, bid);
      if (zone == nullptr || zone->rect.area() == 0)
        return {200, {{"version", 1}, {"reqId", "1"}, {"result", "not_found"}}};
      Zone z = *zone;
      return with_state(on_loop([&] { return backend_.world().clean_zone(id, z); }));
    }
    if (category == 2) {
      auto r = on_loop([&] {
        const Grid& g = backend_.world().grid();
        return backend_.world().clean_zone(id, Zone{0, "house", {}, {0, 0, g.width(), g.height()}});
      });
      return with_state(r);
    }
    return {200, {{"version", 1}, {"reqId", "1"}, {"result", "bad_request"}}};
  }
  return {200, {{"version", 1}, {"reqId", "1"}, {"result", "command_not_found"}}};
}

}  // namespace roboclean::sim
