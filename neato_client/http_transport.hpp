// The I/O boundary of the Neato client: one blocking HTTP exchange at a time per channel.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "base/result.hpp"
#include "base/time.hpp"

namespace roboclean::neato {

using Headers = std::vector<std::pair<std::string, std::string>>;

struct HttpRequest {
  std::string method = "GET";
  std::string url;
  Headers headers;
  std::string body;
  // Requests on one channel share a long-lived connection (one per robot, one for Beehive).
  std::string channel;
};

struct HttpResponse {
  int32_t status = 0;
  Headers headers;  // names lower-cased
  std::string body;

  // The first header named @p name (lower case), or "" when absent.
  std::string header(std::string_view name) const;
};

// One exchange and how far it got: whether the server can have seen the request at all.
struct Exchange {
  Result<HttpResponse> result;
  // False only when the request provably never left this machine (DNS, connect or TLS handshake
  // failed): then even a command that changes the robot may be sent again.
  bool sent = true;
};

/// Performs HTTP exchanges. Thread-safe; calls on different channels may run in parallel.
class HttpTransport {
 public:
  virtual ~HttpTransport() = default;
  /// Sends @p request and waits for the whole response.
  /// @returns the response (any status), or Errc::Timeout / Errc::Transport when none came,
  /// Errc::Protocol when the reply broke the size limits.
  virtual Result<HttpResponse> perform(const HttpRequest& request) = 0;
  /// As perform(), and whether the request can have reached the server. The default is the safe
  /// answer for a transport that cannot tell: every failure may have been delivered.
  virtual Exchange exchange(const HttpRequest& request) { return {perform(request), true}; }
};

}  // namespace roboclean::neato
