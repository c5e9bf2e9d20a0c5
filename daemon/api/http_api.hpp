// The control API over HTTP (cpp-httplib) on TCP addresses and a Unix socket. Requests are parsed
// on httplib's threads, checked (request_checks.hpp), then run on the agents' executor (post +
// wait), so handlers never race the agents. Changes (POST, DELETE) need "Authorization: Bearer
// <token>". No exception from a handler reaches httplib or the loop: it is logged and answered
// 500. README.md lists the limits.
#pragma once

#include <spdlog/logger.h>

#include <atomic>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "base/executor.hpp"
#include "base/result.hpp"
#include "daemon/api/api_settings.hpp"
#include "daemon/api/controller.hpp"
#include "daemon/api/event_hub.hpp"
#include "daemon/api/host_check.hpp"

namespace httplib {
class Server;
}

namespace roboclean::api {

class HttpApi {
 public:
  HttpApi(Executor& executor, Controller& controller, EventHub& hub, Metrics& metrics,
          std::string token);
  ~HttpApi();
  HttpApi(const HttpApi&) = delete;
  HttpApi& operator=(const HttpApi&) = delete;

  // Binds every address and starts serving; returns the endpoints ("http://127.0.0.1:8377",
  // "unix:/run/roboclean/api.sock"). Nothing is left listening on failure. An address off
  // loopback is refused unless settings.allow_remote (then it warns).
  Result<std::vector<std::string>> start(const ApiSettings& settings);
  // New requests get 503 and event streams end; call before stopping the executor.
  void begin_shutdown();
  // Stops the servers and joins their threads.
  void stop();

  // How long a request waits for the executor before it gets 503; such a request is never run
  // later. A handler already running when the time is up is waited for once more as long, and
  // then answered 504 ("may have been applied").
  static constexpr Duration kLoopTimeout{10'000};
  // For tests; call before start().
  void set_loop_timeout(Duration timeout) { loop_timeout_ = timeout; }
  // HTTP threads per listener besides one per allowed event stream: a listener whose every
  // thread holds an event stream could answer nothing else. Idle keep-alive connections hold a
  // thread too (up to 5 s), and a browser opens up to 6, hence more than a few.
  static constexpr int kRequestThreads = 16;

 private:
  struct Listener;
  struct LoopJob;
  void install_routes(httplib::Server& server, bool check_host);
  void add_api_route(httplib::Server& server, std::string_view method, std::string path,
                     ApiReply (Controller::*call)(const ApiRequest&), bool change);
  void add_dashboard(httplib::Server& server) const;
  void add_event_stream(httplib::Server& server);
  ApiReply run_on_loop(std::function<ApiReply()> handler);

  Executor& executor_;
  Controller& controller_;
  EventHub& hub_;
  Metrics& metrics_;
  std::string token_;
  std::string static_dir_;  // the dashboard's files; empty: no dashboard
  Duration loop_timeout_ = kLoopTimeout;
  size_t max_event_streams_ = 32;
  RequestLimits limits_;
  std::unique_ptr<HostCheck> hosts_;
  std::shared_ptr<spdlog::logger> log_;
  std::atomic<bool> stopping_{false};
  std::vector<std::unique_ptr<Listener>> listeners_;
};

// Constant-time comparison of the presented bearer token with ours.
bool token_matches(const std::string& header, const std::string& token);

}  // namespace roboclean::api
