// Replays a cassette over loopback HTTPS and checks every request against it: method, path,
// headers, body, and the Nucleo signature recomputed from the robot's secret key.
#pragma once

#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "simulator_backend/neato_server/https_server.hpp"
#include "simulator_backend/neato_server/tls_certs.hpp"

namespace roboclean::neato::testing {

// Placeholders ("${SECRET_KEY}") and the values this test run uses for them.
using Substitutions = std::map<std::string, std::string>;

std::string substitute(std::string text, const Substitutions& subs);
// Compares a request body with the cassette's; the string "${ANY}" matches any value.
bool json_matches(const nlohmann::json& expected, const nlohmann::json& actual);

class ReplayServer {
 public:
  ReplayServer(nlohmann::json cassette, Substitutions subs, const sim::TlsMaterial& tls);
  ~ReplayServer();

  // Starts on a free port; ${BASE_URL} then stands for https://127.0.0.1:PORT.
  bool start();
  std::string base_url() const { return server_->base_url(); }
  std::vector<std::string> errors() const;
  std::vector<std::string> take_errors();
  size_t remaining() const;
  uint64_t handshakes() const { return server_->handshakes(); }

 private:
  void handle(const httplib::Request& req, httplib::Response& res);
  void check(size_t index, const nlohmann::json& expected, const httplib::Request& req);
  void error(std::string message);

  nlohmann::json cassette_;
  Substitutions subs_;
  std::unique_ptr<sim::HttpsServer> server_;
  mutable std::mutex mutex_;
  std::condition_variable stop_cv_;
  bool stopping_ = false;
  size_t next_ = 0;
  std::vector<std::string> errors_;
};

// Loads tests/neato_client/cassettes/NAME.
nlohmann::json load_cassette(const std::string& name);

}  // namespace roboclean::neato::testing
