#include "daemon/api/http_api.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <future>

#include "base/logging.hpp"

namespace roboclean::api {

struct HttpApi::Listener {
  std::unique_ptr<httplib::Server> server = std::make_unique<httplib::Server>();
  std::thread thread;
  std::string endpoint;
  std::string unix_path;
};

bool token_matches(const std::string& header, const std::string& token) {
  constexpr std::string_view kPrefix = "Bearer ";
  if (token.empty() || !header.starts_with(kPrefix)) return false;
  std::string_view given(header.data() + kPrefix.size(), header.size() - kPrefix.size());
  unsigned char diff = given.size() == token.size() ? 0 : 1;
  for (size_t i = 0; i < token.size(); ++i) {
    diff |= static_cast<unsigned char>(token[i] ^ (i < given.size() ? given[i] : 0));
  }
  return diff == 0;
}

HttpApi::HttpApi(Executor& executor, Controller& controller, EventHub& hub, Metrics& metrics,
                 std::string token)
    : executor_(executor),
      controller_(controller),
      hub_(hub),
      metrics_(metrics),
      token_(std::move(token)),
      log_(logger("api")) {}

HttpApi::~HttpApi() {
  stop();
}

ApiReply HttpApi::run_on_loop(std::function<ApiReply()> handler) {
  if (stopping_) return error_reply(503, "robocleand is stopping");
  auto promise = std::make_shared<std::promise<ApiReply>>();
  auto future = promise->get_future();
  executor_.post([promise, handler = std::move(handler)] { promise->set_value(handler()); });
  auto deadline = std::chrono::steady_clock::now() + kLoopTimeout;
  while (future.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
    if (stopping_ || std::chrono::steady_clock::now() > deadline) {
      return error_reply(503, "robocleand is busy or stopping; try again");
    }
  }
  return future.get();
}

namespace {

using ControllerCall = ApiReply (Controller::*)(const ApiRequest&);

// One route of the API. `path` is as documented and as /metrics labels it; "{id}" stands for
// the number httplib captures.
struct Route {
  const char* method;
  const char* path;
  ControllerCall call;
  bool change;  // needs the bearer token
};

const Route kRoutes[] = {
    {"GET", "/api/v1/status", &Controller::status, false},
    {"GET", "/api/v1/robots", &Controller::robots, false},
    {"GET", "/api/v1/robots/{id}", &Controller::robot, false},
    {"GET", "/api/v1/zones", &Controller::zones, false},
    {"POST", "/api/v1/zones", &Controller::add_zone, true},
    {"DELETE", "/api/v1/zones/{id}", &Controller::delete_zone, true},
    {"GET", "/api/v1/tasks", &Controller::tasks, false},
    {"GET", "/api/v1/tasks/{id}", &Controller::task, false},
    {"POST", "/api/v1/tasks", &Controller::add_task, true},
    {"DELETE", "/api/v1/tasks/{id}", &Controller::cancel_task, true},
    {"GET", "/api/v1/alerts", &Controller::alerts, false},
    {"POST", "/api/v1/alerts/{id}/ack", &Controller::acknowledge_alert, true},
    {"GET", "/api/v1/auctions", &Controller::auctions, false},
    {"POST", "/api/v1/speech", &Controller::speech, true},
    {"GET", "/api/v1/map", &Controller::map, false},
    {"GET", "/api/v1/sensors", &Controller::sensors, false},
    {"GET", "/metrics", &Controller::metrics, false},
};

// The regular expression httplib matches for @p path: "{id}" becomes a captured integer.
std::string path_pattern(std::string_view path) {
  constexpr std::string_view kId = "{id}";
  std::string out(path);
  if (auto at = out.find(kId); at != std::string::npos) out.replace(at, kId.size(), R"((-?\d+))");
  return out;
}

ApiRequest to_api_request(const httplib::Request& req) {
  ApiRequest ar;
  if (req.matches.size() > 1) ar.params["id"] = req.matches[1].str();
  for (const auto& [k, v] : req.params)
    ar.query.emplace(k, v);
  ar.body = req.body;
  ar.client = req.remote_addr.empty() ? "unix-socket" : req.remote_addr;
  return ar;
}

ApiReply unauthorized(httplib::Response& res) {
  res.set_header("WWW-Authenticate", "Bearer realm=\"robocleand\"");
  return error_reply(401,
                     "changes need \"Authorization: Bearer <token>\" with the token "
                     "from the state directory (api-token)");
}

void add_health(httplib::Server& s) {
  s.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("{\"ok\":true}", "application/json");
  });
}

// Errors as JSON, and the connection settings.
void configure_server(httplib::Server& s) {
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (res.body.empty()) {
      res.set_content(
          error_reply(res.status, res.status == 404
                                      ? fmt::format("no such endpoint: {} {}", req.method, req.path)
                                      : "request rejected")
              .body,
          "application/json");
    }
  });
  // httplib writes headers and body separately; without TCP_NODELAY a keep-alive client waits
  // for the delayed ACK (about 40 ms) on every response.
  s.set_tcp_nodelay(true);
  s.set_payload_max_length(64 * 1024);
  s.set_read_timeout(10, 0);
  s.set_write_timeout(10, 0);
}

}  // namespace

void HttpApi::install_routes(httplib::Server& s) {
  for (const Route& route : kRoutes)
    add_api_route(s, route.method, route.path, route.call, route.change);
  add_health(s);
  add_dashboard(s);
  add_event_stream(s);
  configure_server(s);
}

void HttpApi::add_api_route(httplib::Server& s, std::string_view method, std::string path,
                            ApiReply (Controller::*call)(const ApiRequest&), bool change) {
  auto fn = [this, path, call, change](const httplib::Request& req, httplib::Response& res) {
    auto t0 = std::chrono::steady_clock::now();
    ApiReply reply;
    if (change && !token_matches(req.get_header_value("Authorization"), token_)) {
      reply = unauthorized(res);
    } else {
      reply =
          run_on_loop([this, call, ar = to_api_request(req)] { return (controller_.*call)(ar); });
    }
    res.status = reply.status;
    res.set_content(reply.body, reply.content_type.c_str());
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    metrics_.api_request(path, reply.status, secs);
    if (change || reply.status >= 400) {
      log_->info("{} {} -> {}", req.method, req.path, reply.status);
    } else {
      log_->debug("{} {} -> {}", req.method, req.path, reply.status);
    }
  };
  const std::string pattern = path_pattern(path);
  if (method == "GET") {
    s.Get(pattern, fn);
  } else if (method == "POST") {
    s.Post(pattern, fn);
  } else {
    s.Delete(pattern, fn);
  }
}

void HttpApi::add_dashboard(httplib::Server& s) const {
  if (static_dir_.empty()) return;
  // The dashboard: static files only; everything it shows comes from the API above.
  s.set_mount_point("/", static_dir_);
  s.set_file_request_handler([](const httplib::Request&, httplib::Response& res) {
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Cache-Control", "no-cache");
  });
}

void HttpApi::add_event_stream(httplib::Server& s) {
  s.Get("/api/v1/events", [this](const httplib::Request&, httplib::Response& res) {
    auto sub = hub_.subscribe();
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider(
        "text/event-stream",
        [sub, first = std::make_shared<bool>(true)](size_t, httplib::DataSink& sink) {
          if (*first) {
            *first = false;
            std::string hello = ": robocleand event stream\n\n";
            return sink.write(hello.data(), hello.size());
          }
          auto event = sub->next(std::chrono::seconds(15));
          if (sub->closed() && !event) {
            sink.done();
            return true;
          }
          std::string text = event ? *event : std::string(": keep-alive\n\n");
          return sink.is_writable() && sink.write(text.data(), text.size());
        },
        [this, sub](bool) { hub_.unsubscribe(sub); });
  });
}

Result<std::vector<std::string>> HttpApi::start(const ApiSettings& settings) {
  std::vector<std::string> endpoints;
  static_dir_ = settings.static_dir;
  auto give_up = [&](std::string message) -> Result<std::vector<std::string>> {
    stop();
    return fail(Errc::Io, std::move(message));
  };
  for (const auto& address : settings.listen) {
    auto l = std::make_unique<Listener>();
    install_routes(*l->server);
    int bound = address.port == 0
                    ? l->server->bind_to_any_port(address.host)
                    : (l->server->bind_to_port(address.host, address.port) ? address.port : -1);
    if (bound <= 0) {
      return give_up(fmt::format("api.listen: cannot listen on {}", address.to_string()));
    }
    l->endpoint = Endpoint::tcp(address.host, static_cast<uint16_t>(bound)).url();
    listeners_.push_back(std::move(l));
  }
  if (!settings.socket.empty()) {
    auto l = std::make_unique<Listener>();
    install_routes(*l->server);
    l->server->set_address_family(AF_UNIX);
    ::unlink(settings.socket.c_str());  // a socket left by a crash
    if (!l->server->bind_to_port(settings.socket, 80)) {
      return give_up(fmt::format("api.socket: cannot listen on {}", settings.socket));
    }
    ::chmod(settings.socket.c_str(), 0660);
    l->unix_path = settings.socket;
    l->endpoint = Endpoint::unix_socket(settings.socket).url();
    listeners_.push_back(std::move(l));
  }
  for (auto& l : listeners_) {
    httplib::Server* server = l->server.get();
    l->thread = std::thread([server] { server->listen_after_bind(); });
    endpoints.push_back(l->endpoint);
  }
  // stop() only works on a server that is running, so wait until each one is.
  for (auto& l : listeners_) {
    for (int i = 0; i < 2000 && !l->server->is_running(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  return endpoints;
}

void HttpApi::begin_shutdown() {
  stopping_ = true;
  hub_.close();
}

void HttpApi::stop() {
  begin_shutdown();
  for (auto& l : listeners_) {
    l->server->stop();
    if (l->thread.joinable()) l->thread.join();
    if (!l->unix_path.empty()) ::unlink(l->unix_path.c_str());
  }
  listeners_.clear();
}

}  // namespace roboclean::api
