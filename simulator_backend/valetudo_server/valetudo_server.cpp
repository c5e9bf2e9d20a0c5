#include "simulator_backend/valetudo_server/valetudo_server.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>

#include <chrono>
#include <cmath>
#include <condition_variable>

namespace roboclean::sim {
namespace {

using nlohmann::json;

std::string base64(const std::string& in) {
  std::string out(4 * ((in.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(in.data()), int(in.size()));
  out.resize(size_t(std::max(n, 0)));
  return out;
}

const json kCapabilities = {"BasicControlCapability", "ZoneCleaningCapability", "LocateCapability"};

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json; charset=utf-8");
}

void send_text(httplib::Response& res, int status, const std::string& text) {
  res.status = status;
  res.set_content(text, "text/plain; charset=utf-8");
}

}  // namespace

std::pair<double, double> ValetudoFrame::to_robot(double gx, double gy) const {
  double x = gx, y = gy;
  for (int32_t i = 0; i < (quarter_turns % 4 + 4) % 4; ++i) {
    const double t = x;
    x = -y;  // clockwise on a y-down screen
    y = t;
  }
  return {origin_x + cm_per_cell * x, origin_y + cm_per_cell * y};
}

std::pair<double, double> ValetudoFrame::to_grid(double x, double y) const {
  double gx = (x - origin_x) / cm_per_cell, gy = (y - origin_y) / cm_per_cell;
  for (int32_t i = 0; i < (quarter_turns % 4 + 4) % 4; ++i) {
    const double t = gx;
    gx = gy;  // the inverse turn
    gy = -t;
  }
  return {gx, gy};
}

struct ValetudoServer::Robot {
  RobotId id = 0;
  ValetudoFrame frame;
  httplib::Server http;
  std::thread thread;
  int port = 0;
  // Guarded by ValetudoServer::mutex_.
  std::string refuse;
  Duration delay{0};
  std::string map_id = "1";
  bool reachable = true;
  bool stopping = false;
  uint64_t stream_generation = 0;  // drop_streams() ends the streams of older generations
  size_t open_streams = 0;
  std::map<std::string, uint64_t> applied;
  std::condition_variable wake;
};

ValetudoServer::ValetudoServer(Executor& executor, SimulatorBackend& backend,
                               ValetudoServerOptions options)
    : executor_(executor), backend_(backend), options_(std::move(options)) {
  const size_t n = on_loop([this] { return backend_.world().robot_count(); });
  for (size_t i = 1; i <= n; ++i) {
    auto r = std::make_unique<Robot>();
    r->id = RobotId(i);
    // Every robot its own frame, as a real fleet: offsets, and every other one turned.
    r->frame = {1000.0 + 130.0 * double(i), 800.0 + 70.0 * double(i), 50,
                int32_t(i % 2 == 0 ? 1 : 0)};
    if (r->frame.quarter_turns == 1) r->frame.origin_x += 4000;  // keep x positive
    robots_.push_back(std::move(r));
  }
}

ValetudoServer::~ValetudoServer() {
  stop();
}

Result<void> ValetudoServer::start() {
  for (auto& r : robots_) {
    routes(*r);
    r->http.new_task_queue = [] { return new httplib::ThreadPool(8); };
    r->http.set_keep_alive_timeout(options_.keep_alive_seconds);
    const int wanted = options_.first_port == 0 ? 0 : options_.first_port + int(r->id) - 1;
    r->port = wanted == 0 ? r->http.bind_to_any_port(options_.host)
                          : (r->http.bind_to_port(options_.host, wanted) ? wanted : -1);
    if (r->port <= 0) return fail(Errc::Io, fmt::format("robot {}: cannot bind", r->id));
    r->thread = std::thread([&http = r->http] { http.listen_after_bind(); });
    for (int i = 0; i < 5000 && !r->http.is_running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return {};
}

void ValetudoServer::stop() {
  {
    std::lock_guard g(mutex_);
    for (auto& r : robots_) {
      r->stopping = true;
      r->wake.notify_all();
    }
  }
  for (auto& r : robots_) {
    r->http.stop();
    if (r->thread.joinable()) r->thread.join();
  }
}

std::string ValetudoServer::url(RobotId robot) const {
  return fmt::format("http://{}:{}", options_.host, robots_.at(size_t(robot - 1))->port);
}

ValetudoFrame ValetudoServer::frame(RobotId robot) const {
  return robots_.at(size_t(robot - 1))->frame;
}

void ValetudoServer::drop_streams(RobotId robot) {
  std::lock_guard g(mutex_);
  Robot& r = *robots_.at(size_t(robot - 1));
  ++r.stream_generation;
  r.wake.notify_all();
}

size_t ValetudoServer::open_streams(RobotId robot) const {
  std::lock_guard g(mutex_);
  return robots_.at(size_t(robot - 1))->open_streams;
}

// /api/v2/robot/state/attributes/sse: StateAttributesUpdated with the attribute array whenever
// it changed, and a keep-alive comment when nothing was sent for a while. An unreachable
// robot's stream goes silent (the client's idle timeout must notice).
void ValetudoServer::attribute_stream(Robot& r, httplib::Response& res) {
  using Clock = std::chrono::steady_clock;
  struct Sent {
    std::string attributes;
    Clock::time_point at = Clock::now();
  };
  uint64_t generation = 0;
  {
    std::lock_guard g(mutex_);
    generation = r.stream_generation;
    ++r.open_streams;
  }
  auto sent = std::make_shared<Sent>();
  res.set_header("Cache-Control", "no-cache");
  res.set_chunked_content_provider(
      "text/event-stream",
      [this, &r, generation, sent](size_t, httplib::DataSink& sink) {
        {
          std::unique_lock g(mutex_);
          auto ended = [&] { return r.stopping || r.stream_generation != generation; };
          r.wake.wait_for(g, std::chrono::milliseconds(50), ended);
          if (ended()) return false;
          if (!r.reachable) return true;
        }
        std::string out;
        if (options_.push_attributes) {
          json a = attributes(r.id);
          std::string text = a.is_null() ? std::string() : a.dump();
          if (!text.empty() && text != sent->attributes) {
            out = "event: StateAttributesUpdated\ndata: " + text + "\n\n";
            sent->attributes = std::move(text);
          }
        }
        if (out.empty() && Clock::now() - sent->at >= options_.stream_keep_alive)
          out = ": sse-keep-alive\n\n";
        if (out.empty()) return true;
        sent->at = Clock::now();
        return sink.write(out.data(), out.size());
      },
      [this, &r](bool) {
        std::lock_guard g(mutex_);
        --r.open_streams;
      });
}

void ValetudoServer::refuse_next(RobotId robot, std::string message) {
  std::lock_guard g(mutex_);
  robots_.at(size_t(robot - 1))->refuse = std::move(message);
}

void ValetudoServer::slow_next(RobotId robot, Duration delay) {
  std::lock_guard g(mutex_);
  robots_.at(size_t(robot - 1))->delay = delay;
}

void ValetudoServer::set_map_id(RobotId robot, std::string map_id) {
  std::lock_guard g(mutex_);
  robots_.at(size_t(robot - 1))->map_id = std::move(map_id);
}

void ValetudoServer::set_reachable(RobotId robot, bool reachable) {
  std::lock_guard g(mutex_);
  Robot& r = *robots_.at(size_t(robot - 1));
  r.reachable = reachable;
  r.wake.notify_all();
}

uint64_t ValetudoServer::applied(RobotId robot, const std::string& command) const {
  std::lock_guard g(mutex_);
  const auto& a = robots_.at(size_t(robot - 1))->applied;
  auto it = a.find(command);
  return it == a.end() ? 0 : it->second;
}

json ValetudoServer::attributes(RobotId id) {
  auto s = on_loop([&] { return backend_.world().status(id); });
  if (!s) return nullptr;
  std::string value = "idle", flag = "none";
  json status = {{"__class", "StatusStateAttribute"}, {"metaData", json::object()}};
  switch (s->state) {
    case RobotState::Busy:
      if (s->action == RobotAction::MapCleaning) {
        value = "cleaning", flag = "zone";
      } else if (s->action == RobotAction::SuspendedCleaning) {
        value = s->docked ? "docked" : "returning", flag = "resumable";
      } else {
        value = "returning";
      }
      break;
    case RobotState::Paused:
      value = "paused", flag = s->zone ? "zone" : "none";
      break;
    case RobotState::Error:
      if (s->error == kErrorBinFull) {  // Valetudo says this with an event, not a status
        value = s->docked ? "docked" : "idle";
        break;
      }
      value = "error";
      status["error"] = {{"severity", {{"kind", "permanent"}, {"level", "error"}}},
                         {"subsystem", "attachments"},
                         {"message", s->error},
                         {"vendorErrorCode", s->error}};
      break;
    default:
      value = s->docked ? "docked" : "idle";
      break;
  }
  status["value"] = value;
  status["flag"] = flag;
  const std::string battery_flag = s->charging ? "charging" : s->docked ? "charged" : "discharging";
  return json::array({status,
                      {{"__class", "BatteryStateAttribute"},
                       {"metaData", json::object()},
                       {"level", s->charge},
                       {"flag", battery_flag}},
                      {{"__class", "AttachmentStateAttribute"},
                       {"metaData", json::object()},
                       {"type", "dustbin"},
                       {"attached", true}}});
}

json ValetudoServer::map(Robot& r) {
  auto [cell, base] = on_loop([&] {
    SimWorld& w = backend_.world();
    return std::pair{w.position(r.id), w.grid().bases().at(size_t(r.id - 1))};
  });
  auto point = [&](Cell c) {
    auto [x, y] = r.frame.to_robot(c.x + 0.5, c.y + 0.5);
    return json::array({int64_t(std::lround(x)), int64_t(std::lround(y))});
  };
  std::string map_id;
  {
    std::lock_guard g(mutex_);
    map_id = r.map_id;
  }
  return {
      {"__class", "ValetudoMap"},
      {"metaData", {{"version", 2}, {"nonce", fmt::format("{}", r.id)}, {"vendorMapId", map_id}}},
      {"size", {{"x", 5120}, {"y", 5120}}},
      {"pixelSize", 5},
      {"layers", json::array()},
      {"entities",
       {{{"__class", "PointMapEntity"},
         {"type", "robot_position"},
         {"points", point(cell)},
         {"metaData", {{"angle", 0}}}},
        {{"__class", "PointMapEntity"},
         {"type", "charger_location"},
         {"points", point(base)},
         {"metaData", json::object()}}}}};
}

std::pair<int, json> ValetudoServer::control(Robot& r, const std::string& action) {
  auto result = on_loop([&]() -> Result<void> {
    SimWorld& w = backend_.world();
    if (action == "stop") return w.stop(r.id);
    if (action == "pause") return w.pause(r.id);
    if (action == "home") return w.send_to_base(r.id);
    // start: goes on with a paused job, or cleans the whole floor.
    auto s = w.status(r.id);
    if (s && s->state == RobotState::Paused) return w.resume(r.id);
    const Grid& g = w.grid();
    return w.clean_zone(r.id, Zone{0, "house", {}, {0, 0, g.width(), g.height()}});
  });
  if (!result) return {500, json(result.error().message)};
  std::lock_guard g(mutex_);
  ++r.applied[action];
  return {200, "OK"};
}

std::pair<int, json> ValetudoServer::zone_clean(Robot& r, const json& body) {
  const json zones = body.value("zones", json());
  if (!zones.is_array() || zones.empty()) return {400, "Bad Request"};
  if (int32_t(zones.size()) > options_.zone_count) return {500, json("Too many zones")};
  const Grid& grid = backend_.world().grid();  // immutable after construction
  Rect cover{grid.width(), grid.height(), 0, 0};
  for (const json& z : zones) {
    const json pts = z.is_object() ? z.value("points", json()) : json();
    for (const char* k : {"pA", "pB", "pC", "pD"}) {
      if (!pts.is_object() || !pts.contains(k) || !pts[k].is_object() ||
          !pts[k].value("x", json()).is_number() || !pts[k].value("y", json()).is_number())
        return {500, json("Invalid Zone points data")};
    }
    // Like every vendor, only pA and pC count.
    auto a = r.frame.to_grid(pts["pA"]["x"].get<double>(), pts["pA"]["y"].get<double>());
    auto c = r.frame.to_grid(pts["pC"]["x"].get<double>(), pts["pC"]["y"].get<double>());
    const double eps = 1e-6;
    cover.x0 = std::min(cover.x0, int32_t(std::floor(std::min(a.first, c.first) + eps)));
    cover.y0 = std::min(cover.y0, int32_t(std::floor(std::min(a.second, c.second) + eps)));
    cover.x1 = std::max(cover.x1, int32_t(std::ceil(std::max(a.first, c.first) - eps)));
    cover.y1 = std::max(cover.y1, int32_t(std::ceil(std::max(a.second, c.second) - eps)));
  }
  cover = {std::max(cover.x0, 0), std::max(cover.y0, 0), std::min(cover.x1, grid.width()),
           std::min(cover.y1, grid.height())};
  if (cover.area() == 0) return {500, json("Zone is outside the map")};
  auto result = on_loop([&] { return backend_.world().clean_zone(r.id, Zone{0, "", {}, cover}); });
  if (!result) return {500, json(result.error().message)};
  std::lock_guard g(mutex_);
  ++r.applied["zone"];
  return {200, "OK"};
}

void ValetudoServer::routes(Robot& r) {
  httplib::Server& h = r.http;
  // Before every route: auth, the robot's reachability and its slowness.
  h.set_pre_routing_handler([this, &r](const httplib::Request& req, httplib::Response& res) {
    std::unique_lock g(mutex_);
    r.wake.wait_for(g, std::chrono::seconds(60), [&] { return r.reachable || r.stopping; });
    if (!r.reachable) return httplib::Server::HandlerResponse::Handled;  // never answers well
    const Duration delay = std::exchange(r.delay, Duration{0});
    g.unlock();
    if (delay > Duration{0}) std::this_thread::sleep_for(delay);
    res.set_header("X-Valetudo-Version", "2026.08.0-roboclean-sim");
    if (!options_.username.empty() &&
        req.get_header_value("Authorization") !=
            "Basic " + base64(options_.username + ":" + options_.password)) {
      res.set_header("WWW-Authenticate", "Basic");
      send_text(
          res, 401,
          req.has_header("Authorization") ? "Invalid credentials" : "No credentials provided");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  h.Get("/api/v2/robot", [](const httplib::Request&, httplib::Response& res) {
    send_json(res, 200,
              {{"manufacturer", "Valetudo"},
               {"modelName", "RoboCleanSimRobot"},
               {"modelDetails", {{"supportedAttachments", json::array()}}},
               {"implementation", "RoboCleanSimValetudoRobot"}});
  });
  h.Get("/api/v2/robot/capabilities", [](const httplib::Request&, httplib::Response& res) {
    send_json(res, 200, kCapabilities);
  });
  h.Get("/api/v2/robot/state/attributes",
        [this, &r](const httplib::Request&, httplib::Response& res) {
          json a = attributes(r.id);
          if (a.is_null()) return send_text(res, 500, "Error: robot offline");
          send_json(res, 200, a);
        });
  h.Get("/api/v2/robot/state/attributes/sse",
        [this, &r](const httplib::Request&, httplib::Response& res) { attribute_stream(r, res); });
  h.Get("/api/v2/robot/state/map", [this, &r](const httplib::Request&, httplib::Response& res) {
    send_json(res, 200, map(r));
  });
  h.Get("/api/v2/robot/capabilities/ZoneCleaningCapability/properties",
        [this](const httplib::Request&, httplib::Response& res) {
          send_json(res, 200,
                    {{"zoneCount", {{"min", 1}, {"max", options_.zone_count}}},
                     {"iterationCount", {{"min", 1}, {"max", 1}}}});
        });
  // Events: a full bin is one DustBinFullValetudoEvent until it is dismissed ("ok").
  const std::string bin_event = fmt::format("00000000-0000-4000-a000-{:012}", r.id);
  h.Get("/api/v2/events", [this, &r, bin_event](const httplib::Request&, httplib::Response& res) {
    auto s = on_loop([&] { return backend_.world().status(r.id); });
    json events = json::array();
    if (s && s->alert == kAlertBinFull)
      events.push_back({{"__class", "DustBinFullValetudoEvent"},
                        {"metaData", json::object()},
                        {"id", bin_event},
                        {"timestamp", "2026-12-19T06:00:00.000Z"},
                        {"processed", false}});
    send_json(res, 200, events);
  });
  h.Put("/api/v2/events/" + bin_event + "/interact",
        [this, &r](const httplib::Request& req, httplib::Response& res) {
          json body = json::parse(req.body, nullptr, false);
          if (!body.is_object() || body.value("interaction", "") != "ok")
            return send_text(res, 400, "Bad Request");
          auto done = on_loop([&] { return backend_.world().empty_bin(r.id); });
          if (!done)
            return send_text(res, 500, "Failed to interact with event: " + done.error().message);
          {
            std::lock_guard g(mutex_);
            ++r.applied["dismiss"];
          }
          send_json(res, 200, {{"__class", "DustBinFullValetudoEvent"}, {"processed", true}});
        });
  auto put = [this, &r](const std::string& what) {
    return [this, &r, what](const httplib::Request& req, httplib::Response& res) {
      json body = json::parse(req.body, nullptr, false);
      if (req.body.empty() || !body.is_object()) return send_text(res, 400, "Bad Request");
      {
        std::lock_guard g(mutex_);
        if (!r.refuse.empty()) {
          send_json(res, 500, json(std::exchange(r.refuse, {})));
          return;
        }
      }
      std::pair<int, json> out{400, "Bad Request"};
      const std::string action = body.value("action", "");
      if (what == "basic" &&
          (action == "start" || action == "stop" || action == "pause" || action == "home")) {
        out = control(r, action);
      } else if (what == "zone" && action == "clean") {
        out = zone_clean(r, body);
      } else if (what == "locate" && action == "locate") {
        on_loop([&] { return backend_.world().find_me(r.id); });
        out = {200, "OK"};
      }
      if (out.second.is_string() && out.first != 500)
        return send_text(res, out.first, out.second.get<std::string>());
      send_json(res, out.first, out.second);
    };
  };
  h.Put("/api/v2/robot/capabilities/BasicControlCapability", put("basic"));
  h.Put("/api/v2/robot/capabilities/ZoneCleaningCapability", put("zone"));
  h.Put("/api/v2/robot/capabilities/LocateCapability", put("locate"));
}

}  // namespace roboclean::sim
