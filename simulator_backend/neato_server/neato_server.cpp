#include "simulator_backend/neato_server/neato_server.hpp"

#include <chrono>
#include <ctime>
#include <future>
#include <random>
#include <regex>
#include <thread>

namespace roboclean::sim {

using nlohmann::json;

namespace {

std::string hex(std::mt19937_64& rng, size_t n, bool upper) {
  const char* d = upper ? "0123456789ABCDEF" : "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i)
    s.push_back(d[rng() % 16]);
  return s;
}

void send(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

// Headers promise a body that never comes: the connection closes mid-reply.
void drop(httplib::Response& res) {
  res.set_content_provider(64, "application/json",
                           [](size_t, size_t, httplib::DataSink&) { return false; });
}

}  // namespace

NeatoServer::NeatoServer(Executor& executor, SimulatorBackend& backend, std::vector<Zone> zones,
                         NeatoServerOptions options)
    : executor_(executor),
      backend_(backend),
      zones_(std::move(zones)),
      options_(options),
      fault_rng_(options.faults.seed) {
  std::mt19937_64 rng(options.seed != 0 ? options.seed : std::random_device{}());
  const size_t n = on_loop([this] { return backend_.world().robot_count(); });
  for (size_t i = 1; i <= n; ++i) {
    robots_.push_back({RobotId(i),
                       "OPS" + std::to_string(10000 + rng() % 90000) + "-" + hex(rng, 12, true),
                       hex(rng, 32, true)});
    auto& list = boundaries_[RobotId(i)];
    for (const Zone& z : zones_) {
      char id[40];
      std::snprintf(id, sizeof id, "00000000-0000-4000-8000-%012lld", (long long)z.id);
      json b = {{"id", id},           {"type", "polygon"}, {"name", z.name},
                {"color", "#7BB472"}, {"enabled", true},   {"relevancy", nullptr}};
      const Grid& g = backend_.world().grid();
      auto nx = [&](int32_t x) { return std::round(x * 10000.0 / g.width()) / 10000.0; };
      auto ny = [&](int32_t y) { return std::round(y * 10000.0 / g.height()) / 10000.0; };
      const Rect& r = z.rect;
      b["vertices"] = {
          {nx(r.x0), ny(r.y0)}, {nx(r.x1), ny(r.y0)}, {nx(r.x1), ny(r.y1)}, {nx(r.x0), ny(r.y1)}};
      list.emplace_back(std::move(b), z);
    }
  }
  email_ = "sim-" + hex(rng, 6, false) + "@roboclean.invalid";
  password_ = hex(rng, 20, false);
  token_ = hex(rng, 64, false);
  admin_token_ = hex(rng, 32, false);
}

Result<std::unique_ptr<NeatoServer>> NeatoServer::create(Executor& executor,
                                                         SimulatorBackend& backend,
                                                         std::vector<Zone> zones,
                                                         const TlsMaterial& tls,
                                                         NeatoServerOptions options) {
  auto https = HttpsServer::create(tls.cert_pem, tls.key_pem, options.https);
  if (!https) return std::unexpected(https.error());
  std::unique_ptr<NeatoServer> s(new NeatoServer(executor, backend, std::move(zones), options));
  s->https_ = std::move(*https);
  s->routes();
  return s;
}

NeatoServer::~NeatoServer() {
  stop();
}
Result<int> NeatoServer::start() {
  return https_->start();
}
void NeatoServer::stop() {
  if (https_) https_->stop();
}

json NeatoServer::credentials() const {
  json robots = json::array();
  for (const auto& r : robots_)
    robots.push_back({{"id", r.id}, {"serial", r.serial}, {"secret_key", r.secret_key}});
  return {{"beehive_url", base_url() + "/"},
          {"nucleo_url", base_url()},
          {"email", email_},
          {"password", password_},
          {"token", token_},
          {"admin_token", admin_token_},
          {"robots", robots}};
}

void NeatoServer::inject(Fault fault) {
  std::lock_guard g(mutex_);
  faults_.push_back(std::move(fault));
}

bool NeatoServer::apply_fault(const std::string& target, httplib::Response& res) {
  Fault f;
  {
    std::lock_guard g(mutex_);
    auto it = std::find_if(faults_.begin(), faults_.end(), [&](const Fault& x) {
      return x.serial == target || (x.serial.empty() && target != "beehive");
    });
    if (it == faults_.end()) return false;
    f = *it;
    if (--it->count <= 0) faults_.erase(it);
  }
  switch (f.kind) {
    case Fault::Kind::Delay:
      std::this_thread::sleep_for(std::chrono::milliseconds(f.delay_ms));
      return false;  // then answer normally
    case Fault::Kind::Status:
      send(res, f.status, {{"message", "injected fault"}});
      return true;
    case Fault::Kind::Malformed:
      res.status = 200;
      res.set_content(R"({"version":1,"reqId":"1","result":"ok","sta)", "application/json");
      return true;
    case Fault::Kind::Drop:
      drop(res);
      return true;
  }
  return false;
}

FaultCounts NeatoServer::fault_counts() const {
  std::lock_guard g(mutex_);
  return fault_counts_;
}

uint64_t NeatoServer::applied(RobotId id, const std::string& cmd) const {
  std::lock_guard g(mutex_);
  auto it = applied_.find({id, cmd});
  return it == applied_.end() ? 0 : it->second;
}

NeatoServer::RandomKind NeatoServer::draw_fault() {
  if (options_.faults.rate <= 0) return RandomKind::None;
  std::lock_guard g(mutex_);
  if (std::uniform_real_distribution<double>(0, 1)(fault_rng_) >= options_.faults.rate)
    return RandomKind::None;
  const auto kind = RandomKind(1 + fault_rng_() % 6);
  switch (kind) {
    case RandomKind::Status:
      ++fault_counts_.status_5xx;
      break;
    case RandomKind::RateLimit:
      ++fault_counts_.rate_limited;
      break;
    case RandomKind::Hang:
      ++fault_counts_.hangs;
      break;
    case RandomKind::DropBefore:
      ++fault_counts_.drops_before;
      break;
    case RandomKind::DropAfter:
      ++fault_counts_.drops_after;
      break;
    case RandomKind::Malformed:
      ++fault_counts_.malformed;
      break;
    case RandomKind::None:
      break;
  }
  return kind;
}

bool NeatoServer::fault_before(RandomKind kind, httplib::Response& res) {
  uint64_t pick = 0;
  {
    std::lock_guard g(mutex_);
    pick = fault_rng_();
  }
  switch (kind) {
    case RandomKind::Status: {
      static constexpr int kStatus[] = {500, 502, 503, 504};
      const int status = kStatus[pick % 4];
      send(res, status, {{"message", "injected fault"}});
      if (status == 503 && (pick >> 8) % 2 == 0) res.set_header("Retry-After", "1");
      return true;
    }
    case RandomKind::RateLimit: {
      // Every form a server may send, the absurd one included (the client clamps it).
      static constexpr const char* kAfter[] = {"0", "1", "date", "99999999999999999999999"};
      std::string after = kAfter[(pick >> 8) % 4];
      if (after == "date") {
        const auto t = std::chrono::system_clock::now() + std::chrono::seconds(2);
        const std::time_t tt = std::chrono::system_clock::to_time_t(t);
        std::tm tm{};
        gmtime_r(&tt, &tm);
        char buf[64];
        std::strftime(buf, sizeof buf, "%a, %d %b %Y %H:%M:%S GMT", &tm);
        after = buf;
      }
      send(res, 429, {{"message", "Too Many Requests"}});
      res.set_header("Retry-After", after);
      return true;
    }
    case RandomKind::DropBefore:
      drop(res);
      return true;
    default:
      return false;
  }
}

void NeatoServer::reply_after(RandomKind kind, int status, json body, httplib::Response& res) {
  uint64_t pick = 0;
  {
    std::lock_guard g(mutex_);
    pick = fault_rng_();
  }
  switch (kind) {
    case RandomKind::Hang:
      std::this_thread::sleep_for(std::chrono::milliseconds(options_.faults.hang_ms));
      break;
    case RandomKind::DropAfter:
      return drop(res);
    case RandomKind::Malformed: {
      if (pick % 2 == 0) {
        // Truncated, as a proxy cutting the reply would leave it.
        const std::string text = body.dump();
        res.status = status;
        res.set_content(text.substr(0, text.size() / 2), "application/json");
        return;
      }
      // Valid JSON, wrong types.
      if (body.is_array() && !body.empty() && body[0].is_object()) {
        body[0]["name"] = nullptr;
      } else if (body.is_object() && body.contains("state")) {
        body["state"] = "busy";
        body["details"] = {{"charge", "full"}, {"isDocked", 1}};
      } else if (body.is_object() && body.contains("access_token")) {
        body["access_token"] = 12345;
      } else if (body.is_object()) {
        body["result"] = nullptr;
      }
      break;
    }
    default:
      break;
  }
  send(res, status, body);
}

bool NeatoServer::authorized(const httplib::Request& req) {
  const std::string auth = req.get_header_value("Authorization");
  if (auth == "Bearer " + token_) return true;
  static const std::string kPrefix = "Token token=";
  if (!auth.starts_with(kPrefix)) return false;
  std::lock_guard g(mutex_);
  return sessions_.contains(auth.substr(kPrefix.size()));
}

void NeatoServer::routes() {
  auto& http = https_->http();
  http.Post("/sessions", [this](const httplib::Request& req, httplib::Response& res) {
    ++requests_;
    if (apply_fault("beehive", res)) return;
    const RandomKind fault = draw_fault();
    if (fault_before(fault, res)) return;
    json body = json::parse(req.body, nullptr, false);
    auto text = [&](const char* key) {
      return body.is_object() && body.contains(key) && body[key].is_string()
                 ? body[key].get<std::string>()
                 : std::string();
    };
    if (text("email") != email_ || text("password") != password_)
      return send(res, 403, {{"message", "Invalid email or password"}});
    static thread_local std::mt19937_64 rng{std::random_device{}()};
    std::string session = hex(rng, 64, false);
    {
      std::lock_guard g(mutex_);
      sessions_.insert(session);
    }
    reply_after(fault, 200, {{"access_token", session}}, res);
  });
  http.Get("/users/me/robots", [this](const httplib::Request& req, httplib::Response& res) {
    ++requests_;
    if (apply_fault("beehive", res)) return;
    const RandomKind fault = draw_fault();
    if (fault_before(fault, res)) return;
    if (!authorized(req)) return send(res, 401, {{"message", "Unauthorized"}});
    json list = json::array();
    for (const auto& r : robots_)
      list.push_back({{"serial", r.serial},
                      {"prefix", nullptr},
                      {"name", "Sim Botvac " + std::to_string(r.id)},
                      {"model", "BotVacD7Connected"},
                      {"firmware", "4.5.3-189"},
                      {"secret_key", r.secret_key},
                      {"linked_at", "2024-01-01T00:00:00Z"},
                      {"nucleo_url", base_url()},
                      {"traits", {"maps", "persistent_maps"}}});
    reply_after(fault, 200, std::move(list), res);
  });
  http.Get(R"(/users/me/robots/([^/]+)/persistent_maps)",
           [this](const httplib::Request& req, httplib::Response& res) {
             ++requests_;
             if (!authorized(req)) return send(res, 401, {{"message", "Unauthorized"}});
             const std::string serial = req.matches[1];
             if (std::none_of(robots_.begin(), robots_.end(),
                              [&](const auto& r) { return r.serial == serial; }))
               return send(res, 404, {{"message", "Robot not found"}});
             send(res, 200,
                  json::array({{{"id", options_.map_id},
                                {"name", "Factory floor"},
                                {"url", "https://maps.invalid/floor.png"},
                                {"raw_floor_map_url", "https://maps.invalid/raw.png"},
                                {"url_valid_for_seconds", 300}}}));
           });
  http.Post(R"(/vendors/([^/]+)/robots/([^/]+)/messages)",
            [this](const httplib::Request& req, httplib::Response& res) {
              ++requests_;
              const std::string serial = req.matches[2];
              if (apply_fault(serial, res)) return;
              const RandomKind fault = draw_fault();
              if (fault_before(fault, res)) return;
              Reply r = nucleo(req, req.matches[1], serial);
              reply_after(fault, r.status, std::move(r.body), res);
            });
  if (!options_.admin) return;
  http.Get("/_sim/stats", [this](const httplib::Request& req, httplib::Response& res) {
    if (req.get_header_value("Authorization") != "Bearer " + admin_token_)
      return send(res, 401, {{"message", "Unauthorized"}});
    const FaultCounts f = fault_counts();
    send(res, 200,
         {{"handshakes", handshakes()},
          {"requests", requests()},
          {"faults",
           {{"status_5xx", f.status_5xx},
            {"rate_limited", f.rate_limited},
            {"hangs", f.hangs},
            {"drops_before", f.drops_before},
            {"drops_after", f.drops_after},
            {"malformed", f.malformed}}}});
  });
  http.Post("/_sim/faults", [this](const httplib::Request& req, httplib::Response& res) {
    if (req.get_header_value("Authorization") != "Bearer " + admin_token_)
      return send(res, 401, {{"message", "Unauthorized"}});
    json j = json::parse(req.body, nullptr, false);
    static const std::map<std::string, Fault::Kind> kinds = {{"delay", Fault::Kind::Delay},
                                                             {"status", Fault::Kind::Status},
                                                             {"drop", Fault::Kind::Drop},
                                                             {"malformed", Fault::Kind::Malformed}};
    if (!j.is_object() || !kinds.contains(j.value("kind", "")))
      return send(res, 400, {{"message", "kind must be delay, status, drop or malformed"}});
    inject({kinds.at(j["kind"]), j.value("serial", ""), j.value("count", 1), j.value("delay_ms", 0),
            j.value("status", 503)});
    send(res, 200, {{"result", "ok"}});
  });
}

}  // namespace roboclean::sim
