// A raw TCP client for hostile HTTP tests: sends bytes exactly as given (no library fixing them
// up) and reads what comes back until the server closes or a deadline passes. Timeouts are
// scaled() like the other helpers' (ROBOCLEAN_TEST_TIMEOUT_SCALE).
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "tests/support/eventually.hpp"

namespace roboclean::testing {

class RawConnection {
 public:
  explicit RawConnection(uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  bool connected() const { return fd_ >= 0; }
  bool closed() const { return closed_; }
  bool send(std::string_view bytes) {
    while (!bytes.empty()) {
      ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(size_t(n));
    }
    return true;
  }
  void shutdown_write() { ::shutdown(fd_, SHUT_WR); }
  // What arrives within scaled(`timeout`) in one recv ("" on timeout or close).
  std::string read_some(std::chrono::milliseconds timeout) {
    return read_some_by(std::chrono::steady_clock::now() + scaled(timeout));
  }
  // The same by a deadline, which a caller keeping its own (scaled) one passes as it is.
  std::string read_some_by(std::chrono::steady_clock::time_point deadline) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{fd_, POLLIN, 0};
    if (closed_ || ::poll(&p, 1, int(std::max<int64_t>(left.count(), 0))) <= 0) return "";
    char buf[8192];
    ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) {
      closed_ = true;
      return "";
    }
    return std::string(buf, size_t(n));
  }
  // Reads until the peer closes, `until` appears in what was read, or scaled(`timeout`) passes.
  std::string read(std::chrono::milliseconds timeout, std::string_view until = {}) {
    std::string got;
    auto end = std::chrono::steady_clock::now() + scaled(timeout);
    for (;;) {
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      if (left.count() <= 0 || closed_) return got;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, int(left.count())) <= 0) continue;
      char buf[8192];
      ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        closed_ = true;
        return got;
      }
      got.append(buf, size_t(n));
      if (!until.empty() && got.find(until) != std::string::npos) return got;
    }
  }

 private:
  int fd_ = -1;
  bool closed_ = false;
};

// Whether `got` holds one whole response: headers and as much body as Content-Length says
// (`head_only`: the answer to a HEAD request, headers only).
// (A response without a length, such as an event stream, is whole only when the server closes.)
inline bool whole_response(std::string_view got, bool head_only = false) {
  auto end = got.find("\r\n\r\n");
  if (end == std::string_view::npos) return false;
  if (head_only) return true;  // an answer to HEAD has a length but no body
  std::string head(got.substr(0, end));
  for (auto& c : head)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  auto at = head.find("\r\ncontent-length:");
  if (at == std::string::npos) return false;
  size_t length = std::stoul(head.substr(at + 17));
  return got.size() >= end + 4 + length;
}

// Sends `request` and returns the first response ("" if it could not connect or the server said
// nothing in scaled(`timeout`)). No half-close: cpp-httplib takes a half-closed socket for a dead
// one and does not answer at all.
inline std::string raw_exchange(uint16_t port, std::string_view request,
                                std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  RawConnection c(port);
  if (!c.connected()) return "";
  c.send(request);  // the server may refuse before reading it all; what it answered counts
  std::string got;
  auto end = std::chrono::steady_clock::now() + scaled(timeout);
  while (!whole_response(got, request.starts_with("HEAD "))) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    std::string more = c.read_some_by(end);  // not read_some(), which would scale again
    if (more.empty() && c.closed()) break;
    got += more;
  }
  return got;
}

// The status code of the first response in `response`, or 0.
inline int status_of(std::string_view response) {
  if (!response.starts_with("HTTP/1.")) return 0;
  auto sp = response.find(' ');
  if (sp == std::string_view::npos || sp + 4 > response.size()) return 0;
  return std::stoi(std::string(response.substr(sp + 1, 3)));
}

// The body of a response with Content-Length (the first one), or "".
inline std::string body_of(std::string_view response) {
  auto end = response.find("\r\n\r\n");
  if (end == std::string_view::npos) return "";
  return std::string(response.substr(end + 4));
}

}  // namespace roboclean::testing
