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

void HttpApi::install_routes(httplib::Server& s) {
  using Handler = ApiReply (Controller::*)(const ApiRequest&);
  auto add = [&](const char* method, std::string pattern, std::string route, Handler h,
                 bool change) {
    auto fn = [this, route, h, change](const httplib::Request& req, httplib::Response& res) {
      auto t0 = std::chrono::steady_clock::now();
      ApiReply reply;
      if (change && !token_matches(req.get_header_value("Authorization"), token_)) {
        reply = error_reply(401,
                            "changes need \"Authorization: Bearer <token>\" with the token "
                            "from the state directory (api-token)");
        res.set_header("WWW-Authenticate", "Bearer realm=\"robocleand\"");
      } else {
        ApiRequest ar;
        if (req.matches.size() > 1) ar.params["id"] = req.matches[1].str();
        for (const auto& [k, v] : req.params)
          ar.query.emplace(k, v);
        ar.body = req.body;
        ar.client = req.remote_addr.empty() ? "unix-socket" : req.remote_addr;
        reply = run_on_loop([this, h, ar = std::move(ar)] { return (controller_.*h)(ar); });
      }
      res.status = reply.status;
      res.set_content(reply.body, reply.content_type.c_str());
      double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      metrics_.api_request(route, reply.status, secs);
      if (change || reply.status >= 400) {
        log_->info("{} {} -> {}", req.method, req.path, reply.status);
      } else {
        log_->debug("{} {} -> {}", req.method, req.path, reply.status);
      }
    };
    if (std::string_view(method) == "GET") {
      s.Get(pattern, fn);
    } else if (std::string_view(method) == "POST") {
      s.Post(pattern, fn);
    } else {
      s.Delete(pattern, fn);
    }
  };
  const std::string id = R"(/(-?\d+))";
  add("GET", "/api/v1/status", "/api/v1/status", &Controller::status, false);
  add("GET", "/api/v1/robots", "/api/v1/robots", &Controller::robots, false);
  add("GET", "/api/v1/robots" + id, "/api/v1/robots/{id}", &Controller::robot, false);
  add("GET", "/api/v1/zones", "/api/v1/zones", &Controller::zones, false);
  add("POST", "/api/v1/zones", "/api/v1/zones", &Controller::add_zone, true);
  add("DELETE", "/api/v1/zones" + id, "/api/v1/zones/{id}", &Controller::delete_zone, true);
  add("GET", "/api/v1/tasks", "/api/v1/tasks", &Controller::tasks, false);
  add("GET", "/api/v1/tasks" + id, "/api/v1/tasks/{id}", &Controller::task, false);
  add("POST", "/api/v1/tasks", "/api/v1/tasks", &Controller::add_task, true);
  add("DELETE", "/api/v1/tasks" + id, "/api/v1/tasks/{id}", &Controller::cancel_task, true);
  add("GET", "/api/v1/alerts", "/api/v1/alerts", &Controller::alerts, false);
  add("POST", "/api/v1/alerts" + id + "/ack", "/api/v1/alerts/{id}/ack",
      &Controller::acknowledge_alert, true);
  add("GET", "/api/v1/auctions", "/api/v1/auctions", &Controller::auctions, false);
  add("POST", "/api/v1/speech", "/api/v1/speech", &Controller::speech, true);
  add("GET", "/api/v1/map", "/api/v1/map", &Controller::map, false);
  add("GET", "/api/v1/sensors", "/api/v1/sensors", &Controller::sensors, false);
  add("GET", "/metrics", "/metrics", &Controller::metrics, false);
  s.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
    res.set_content("{\"ok\":true}", "application/json");
  });
  if (!static_dir_.empty()) {
    // The dashboard: static files only; everything it shows comes from the API above.
    s.set_mount_point("/", static_dir_);
    s.set_file_request_handler([](const httplib::Request&, httplib::Response& res) {
      res.set_header("Content-Security-Policy",
                     "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
      res.set_header("X-Content-Type-Options", "nosniff");
      res.set_header("Cache-Control", "no-cache");
    });
  }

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

Result<std::vector<std::string>> HttpApi::start(const ApiSettings& settings) {
  std::vector<std::string> endpoints;
  static_dir_ = settings.static_dir;
  auto give_up = [&](std::string message) -> Result<std::vector<std::string>> {
    stop();
    return fail(Errc::Io, std::move(message));
  };
  for (const auto& address : settings.listen) {
    auto colon = address.rfind(':');
    std::string host = address.substr(0, colon);
    int port = std::stoi(address.substr(colon + 1));
    if (host.size() > 2 && host.front() == '[') host = host.substr(1, host.size() - 2);
    auto l = std::make_unique<Listener>();
    install_routes(*l->server);
    int bound = port == 0 ? l->server->bind_to_any_port(host)
                          : (l->server->bind_to_port(host, port) ? port : -1);
    if (bound <= 0) return give_up(fmt::format("api.listen: cannot listen on {}", address));
    l->endpoint = host.find(':') != std::string::npos ? fmt::format("http://[{}]:{}", host, bound)
                                                      : fmt::format("http://{}:{}", host, bound);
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
    l->endpoint = "unix:" + settings.socket;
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
