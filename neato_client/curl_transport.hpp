// HttpTransport on libcurl: one long-lived easy handle per channel, so every robot keeps its
// TLS connection between polls (daemon-conventions.md §3.1-3.4).
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "neato_client/http_transport.hpp"
#include "neato_client/neato_config.hpp"

namespace roboclean::neato {

struct CurlOptions {
  Timeouts timeouts;
  std::string ca_file;            // empty = system store; verification is always on
  std::string pinned_public_key;  // empty = no pin
  std::string user_agent = default_user_agent();
  bool allow_http = false;  // plain http:// (never for the cloud; for local tools only)
  // A reply beyond these is cut off (Errc::Protocol): the cloud's replies are a few KiB.
  size_t max_body_bytes = size_t{1} << 20;
  size_t max_header_bytes = size_t{64} << 10;
};

struct TransportStats {
  uint64_t requests = 0;
  uint64_t connections = 0;  // new connections (each one a TLS handshake)
};

class CurlTransport final : public HttpTransport {
 public:
  // curl_global_init must have been called (main() does; tests use a global environment).
  explicit CurlTransport(CurlOptions options);
  ~CurlTransport() override;
  CurlTransport(const CurlTransport&) = delete;
  CurlTransport& operator=(const CurlTransport&) = delete;

  Result<HttpResponse> perform(const HttpRequest& request) override;
  Exchange exchange(const HttpRequest& request) override;
  TransportStats stats() const;

 private:
  struct Channel;
  Channel& channel(const std::string& name);

  CurlOptions options_;
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Channel>> channels_;
  std::atomic<uint64_t> requests_{0};
  std::atomic<uint64_t> connections_{0};
};

CurlOptions curl_options(const NeatoBackendConfig& config);

// Whether a transfer that ended with libcurl code @p curl_code provably never sent the request:
// name resolution, connect and TLS handshake failures, and a timeout before any request byte
// went out (@p request_bytes is CURLINFO_REQUEST_SIZE). Everything else may have been delivered.
bool never_sent(int curl_code, long request_bytes);

}  // namespace roboclean::neato
