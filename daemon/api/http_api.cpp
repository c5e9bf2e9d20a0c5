#include "daemon/api/http_api.hpp"

#include <fmt/format.h>
#include <httplib.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "base/caught.hpp"
#include "base/logging.hpp"
#include "daemon/api/request_checks.hpp"
#include "daemon/api/safe_text.hpp"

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

// One request's trip to the loop. The loop runs the handler only if the waiting thread has not
// given up on it: a client told 503 must never see its change applied later.
struct HttpApi::LoopJob {
  enum class Stage { Queued, Running, Done, Cancelled };
  std::mutex mutex;
  std::condition_variable done;
  Stage stage = Stage::Queued;
  ApiReply reply;
};

namespace {

// The exception barrier of a handler: whatever it throws is logged and answered 500.
ApiReply guarded(const std::function<ApiReply()>& handler, spdlog::logger& log) {
  try {
    return handler();
  } catch (const std::exception& e) {
    log.error("API handler failed: {}", e.what());
  } catch (...) {
    log.error("API handler failed: an exception that is no std::exception");
  }
  count_caught("api");
  return error_reply(500, "internal error; robocleand goes on, and its log says more");
}

}  // namespace

ApiReply HttpApi::run_on_loop(std::function<ApiReply()> handler) {
  using Stage = LoopJob::Stage;
  if (stopping_) return error_reply(503, "robocleand is stopping");
  auto job = std::make_shared<LoopJob>();
  executor_.post([job, handler = std::move(handler), log = log_] {
    {
      std::lock_guard lock(job->mutex);
      if (job->stage == Stage::Cancelled) return;
      job->stage = Stage::Running;
    }
    auto finish = [job](ApiReply reply) {
      std::lock_guard lock(job->mutex);
      job->reply = std::move(reply);
      job->stage = Stage::Done;
      job->done.notify_all();
    };
    ApiReply reply = guarded(handler, *log);
    if (!reply.later) return finish(std::move(reply));
    // The answer comes later, on the loop (a robot command): the job stays Running until then.
    auto later = std::move(reply.later);
    ApiReply failed = guarded(
        [&] {
          later(finish);
          return ApiReply{};
        },
        *log);
    if (failed.status != 200) finish(std::move(failed));
  });
  auto deadline = std::chrono::steady_clock::now() + loop_timeout_;
  std::unique_lock lock(job->mutex);
  while (job->stage != Stage::Done) {
    job->done.wait_for(lock, std::chrono::milliseconds(50));
    if (job->stage == Stage::Done) break;
    auto now = std::chrono::steady_clock::now();
    if (job->stage == Stage::Queued && (stopping_ || now > deadline)) {
      job->stage = Stage::Cancelled;
      return error_reply(503, "robocleand is busy or stopping; nothing was done; try again");
    }
    if (job->stage == Stage::Running && now > deadline + loop_timeout_) {
      return error_reply(504,
                         "robocleand took too long; the request may have been applied: "
                         "look before you try again");
    }
  }
  return std::move(job->reply);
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
    {"POST", "/api/v1/robots/{id}/commands", &Controller::command_robot, true},
    {"GET", "/api/v1/zones", &Controller::zones, false},
    {"POST", "/api/v1/zones", &Controller::add_zone, true},
    {"PUT", "/api/v1/zones/{id}", &Controller::update_zone, true},
    {"DELETE", "/api/v1/zones/{id}", &Controller::delete_zone, true},
    {"GET", "/api/v1/tasks", &Controller::tasks, false},
    {"GET", "/api/v1/tasks/{id}", &Controller::task, false},
    {"POST", "/api/v1/tasks", &Controller::add_task, true},
    {"DELETE", "/api/v1/tasks/{id}", &Controller::cancel_task, true},
    {"PATCH", "/api/v1/tasks/{id}", &Controller::update_task, true},
    {"GET", "/api/v1/alerts", &Controller::alerts, false},
    {"GET", "/api/v1/alerts/{id}", &Controller::alert, false},
    {"POST", "/api/v1/alerts/{id}/ack", &Controller::acknowledge_alert, true},
    {"GET", "/api/v1/record", &Controller::record, false},
    {"GET", "/api/v1/auctions", &Controller::auctions, false},
    {"POST", "/api/v1/speech", &Controller::speech, true},
    {"GET", "/api/v1/map", &Controller::map, false},
    {"GET", "/api/v1/floor", &Controller::floor, false},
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
          error_reply(res.status, res.status == 404 ? fmt::format("no such endpoint: {} {}",
                                                                  req.method, quote_bytes(req.path))
                                                    : "request rejected")
              .body,
          "application/json");
    }
  });
  // Every answer, errors too: never sniffed, never framed, no active content (the dashboard's
  // files set their own policy).
  s.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    res.set_header("X-Content-Type-Options", "nosniff");
    if (!res.has_header("Content-Security-Policy")) {
      res.set_header("Content-Security-Policy", "default-src 'none'; frame-ancestors 'none'");
    }
  });
  // httplib writes headers and body separately; without TCP_NODELAY a keep-alive client waits
  // for the delayed ACK (about 40 ms) on every response.
  s.set_tcp_nodelay(true);
  s.set_read_timeout(10, 0);
  s.set_write_timeout(10, 0);
}

}  // namespace

void HttpApi::install_routes(httplib::Server& s, bool check_host) {
  for (const Route& route : kRoutes)
    add_api_route(s, route.method, route.path, route.call, route.change);
  add_health(s);
  add_dashboard(s);
  add_event_stream(s);
  configure_server(s);
  s.set_payload_max_length(limits_.max_body);
  // Before the static files, the routes and the body: a refused request costs no read.
  const HostCheck* hosts = check_host ? hosts_.get() : nullptr;
  s.set_pre_routing_handler([this, hosts](const httplib::Request& req, httplib::Response& res) {
    auto refusal = check_request(req, limits_, hosts);
    if (!refusal) return httplib::Server::HandlerResponse::Unhandled;
    res.status = refusal->status;
    res.set_content(refusal->body, refusal->content_type.c_str());
    metrics_.api_request("refused", refusal->status, 0.0);
    log_->info("refused {} {}: {}", req.method, quote_bytes(req.path), refusal->body);
    return httplib::Server::HandlerResponse::Handled;
  });
  // The barrier for what runs on httplib's threads (parsing our way, the checks above).
  s.set_exception_handler([this](const httplib::Request& req, httplib::Response& res,
                                 std::exception_ptr ep) {
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      log_->error("{} {} failed: {}", req.method, quote_bytes(req.path), e.what());
    } catch (...) {
      log_->error("{} {} failed", req.method, quote_bytes(req.path));
    }
    count_caught("api");
    ApiReply reply = error_reply(500, "internal error; robocleand goes on, and its log says more");
    res.status = reply.status;
    res.set_content(reply.body, reply.content_type.c_str());
  });
  // One thread per allowed event stream and kRequestThreads for the rest, so streams can never
  // take every thread; connections beyond wait in the accept queue.
  const size_t threads = max_event_streams_ + kRequestThreads;
  s.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
}

void HttpApi::add_api_route(httplib::Server& s, std::string_view method, std::string path,
                            ApiReply (Controller::*call)(const ApiRequest&), bool change) {
  auto fn = [this, path, call, change](const httplib::Request& req, httplib::Response& res) {
    auto t0 = std::chrono::steady_clock::now();
    ApiReply reply;
    if (change && !token_matches(req.get_header_value("Authorization"), token_)) {
      reply = unauthorized(res);
    } else if (!is_valid_utf8(req.body)) {
      reply = error_reply(400, "body: not valid UTF-8");
    } else {
      reply =
          run_on_loop([this, call, ar = to_api_request(req)] { return (controller_.*call)(ar); });
    }
    res.status = reply.status;
    for (const auto& [name, value] : reply.headers)
      res.set_header(name, value);
    res.set_content(reply.body, reply.content_type.c_str());
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    metrics_.api_request(path, reply.status, secs);
    if (change || reply.status >= 400) {
      log_->info("{} {} -> {}", req.method, quote_bytes(req.path), reply.status);
    } else {
      log_->debug("{} {} -> {}", req.method, quote_bytes(req.path), reply.status);
    }
  };
  const std::string pattern = path_pattern(path);
  if (method == "GET") {
    s.Get(pattern, fn);
  } else if (method == "POST") {
    s.Post(pattern, fn);
  } else if (method == "PATCH") {
    s.Patch(pattern, fn);
  } else if (method == "PUT") {
    s.Put(pattern, fn);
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
    auto sub = hub_.try_subscribe(max_event_streams_);
    if (!sub) {
      ApiReply busy =
          error_reply(503, fmt::format("{} event streams are open already (api.max_event_streams)",
                                       max_event_streams_));
      res.status = busy.status;
      res.set_header("Retry-After", "10");
      res.set_content(busy.body, busy.content_type.c_str());
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    // The provider runs outside httplib's exception handler: it must not throw.
    res.set_chunked_content_provider(
        "text/event-stream",
        [sub, first = std::make_shared<bool>(true), log = log_](size_t, httplib::DataSink& sink) {
          try {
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
          } catch (const std::exception& e) {
            log->error("event stream failed: {}", e.what());
            count_caught("api");
            return false;
          }
        },
        [this, sub](bool) { hub_.unsubscribe(sub); });
  });
}

Result<std::vector<std::string>> HttpApi::start(const ApiSettings& settings) {
  std::vector<std::string> endpoints;
  static_dir_ = settings.static_dir;
  max_event_streams_ = size_t(std::max(settings.max_event_streams, 1));
  std::vector<std::string> names = settings.allowed_hosts;
  for (const auto& address : settings.listen) {
    if (is_loopback_host(address.host)) {
      names.push_back(address.host);
    } else if (!settings.allow_remote) {
      return fail(Errc::Invalid,
                  fmt::format("api.listen: {} is not a loopback address; the API has no TLS, so "
                              "set api.allow_remote = true only behind a firewall or proxy",
                              address.to_string()));
    } else {
      log_->warn(
          "the API listens on {}, off loopback (api.allow_remote): anyone who reaches it "
          "can read the fleet, and its token travels in clear",
          address.to_string());
      names.push_back(address.host);
    }
  }
  hosts_ = std::make_unique<HostCheck>(std::move(names));
  auto give_up = [&](std::string message) -> Result<std::vector<std::string>> {
    stop();
    return fail(Errc::Io, std::move(message));
  };
  for (const auto& address : settings.listen) {
    auto l = std::make_unique<Listener>();
    install_routes(*l->server, true);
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
    install_routes(*l->server, false);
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
