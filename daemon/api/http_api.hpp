// The control API over HTTP (cpp-httplib) on TCP addresses and a Unix socket. Requests are parsed
// on httplib's threads, then run on the agents' executor (post + wait), so handlers never race
// the agents. Changes (POST, DELETE) need "Authorization: Bearer <token>".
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
  // "unix:/run/roboclean/api.sock"). Nothing is left listening on failure.
  Result<std::vector<std::string>> start(const ApiSettings& settings);
  // New requests get 503 and event streams end; call before stopping the executor.
  void begin_shutdown();
  // Stops the servers and joins their threads.
  void stop();

  // How long a request waits for the executor before it gets 503.
  static constexpr Duration kLoopTimeout{10'000};

 private:
  struct Listener;
  void install_routes(httplib::Server& server);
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
  std::shared_ptr<spdlog::logger> log_;
  std::atomic<bool> stopping_{false};
  std::vector<std::unique_ptr<Listener>> listeners_;
};

// Constant-time comparison of the presented bearer token with ours.
bool token_matches(const std::string& header, const std::string& token);

}  // namespace roboclean::api
