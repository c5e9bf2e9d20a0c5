// A loopback HTTPS server on cpp-httplib: port 0, long keep-alive, a thread per connection,
// and a count of TLS handshakes (one per accepted connection).
#pragma once

#include <httplib.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "base/result.hpp"

namespace roboclean::sim {

struct HttpsOptions {
  std::string host = "127.0.0.1";
  int port = 0;                  // 0 = any free port
  size_t threads = 64;           // each keep-alive connection holds one while open
  int keep_alive_seconds = 130;  // beyond libcurl's 118 s idle max age; stop() waits for it
  int read_timeout_seconds = 5;
};

class HttpsServer {
 public:
  // Errc::Invalid when the certificate or key does not load.
  static Result<std::unique_ptr<HttpsServer>> create(const std::string& cert_pem,
                                                     const std::string& key_pem,
                                                     HttpsOptions options = {});
  ~HttpsServer();

  httplib::Server& http() { return *server_; }
  // Binds and starts serving on a thread; returns the port.
  Result<int> start();
  void stop();
  int port() const { return port_; }
  std::string base_url() const;
  uint64_t handshakes() const { return handshakes_->load(); }

 private:
  HttpsServer() = default;
  std::unique_ptr<httplib::SSLServer> server_;
  HttpsOptions options_;
  std::shared_ptr<std::atomic<uint64_t>> handshakes_ = std::make_shared<std::atomic<uint64_t>>(0);
  std::thread thread_;
  int port_ = 0;
};

}  // namespace roboclean::sim
