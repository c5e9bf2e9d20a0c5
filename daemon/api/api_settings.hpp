// Where the control API listens and what it serves ([api] in the config), and the fixed limits
// on what it accepts.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "base/endpoint.hpp"

namespace roboclean::api {

// Checked before a request's body is read (request_checks.hpp); fixed, and documented in
// README.md. (cpp-httplib itself caps a request line and each header line at 8 KiB.)
struct RequestLimits {
  size_t max_body = 64 * 1024;          // Content-Length above: 413, unread
  size_t max_headers = 64;              // header fields above: 431
  size_t max_header_bytes = 16 * 1024;  // names and values together above: 431
  size_t max_path = 2048;               // decoded path above: 414
};

struct ApiSettings {
  std::vector<Endpoint> listen{Endpoint::tcp("127.0.0.1", 8377)};  // port 0 = any free port
  std::string socket;                                              // Unix socket path; empty = none
  std::string token_file;                                          // default <state_dir>/api-token
  std::string static_dir;  // the web dashboard's files, served at /; empty = no dashboard
  // Listening on an address other than loopback must be asked for: the API has no TLS.
  bool allow_remote = false;
  // Host header names (besides loopback names, IP literals and the listen hosts) that TCP
  // requests may carry; anything else is refused (DNS rebinding).
  std::vector<std::string> allowed_hosts;
  // Open /api/v1/events streams at most (each holds an HTTP thread); 503 beyond.
  int max_event_streams = 32;
};

}  // namespace roboclean::api
