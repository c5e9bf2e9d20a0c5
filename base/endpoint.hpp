// Where a server listens or a client connects: a TCP host and port, or a Unix socket path.
// Written "HOST:PORT" ("127.0.0.1:8377", "[::1]:8377", "localhost:0") or "unix:PATH"; the one
// parser of that syntax for the configuration, the API server and the command line.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "base/result.hpp"

namespace roboclean {

struct Endpoint {
  enum class Kind : uint8_t { Tcp, UnixSocket };

  Kind kind = Kind::Tcp;
  std::string host;   ///< Tcp: a name or address; an IPv6 address without its brackets
  uint16_t port = 0;  ///< Tcp: 0 = any free port (listening only)
  std::string path;   ///< UnixSocket

  static Endpoint tcp(std::string host, uint16_t port);
  static Endpoint unix_socket(std::string path);

  bool is_tcp() const { return kind == Kind::Tcp; }
  /// The written form, which parse_endpoint() reads back: "[::1]:8377", "unix:/run/api.sock".
  std::string to_string() const;
  /// As a client would name it: "http://127.0.0.1:8377", "http://[::1]:8377", "unix:/run/x".
  std::string url() const;

  bool operator==(const Endpoint&) const = default;
};

/// The longest Unix socket path the kernel takes (sockaddr_un::sun_path less its NUL).
inline constexpr size_t kMaxSocketPath = 107;
/// The longest host name DNS allows.
inline constexpr size_t kMaxHostName = 253;

/// Parses "HOST:PORT", "[IPV6]:PORT" or "unix:PATH". Errors say what is wrong, not where: the
/// caller knows the setting or option (e.g. "port 65536 is out of range 0-65535").
Result<Endpoint> parse_endpoint(std::string_view text);
/// A Unix socket path on its own (api.socket, --socket): not empty, not too long for the kernel.
Result<Endpoint> parse_socket_path(std::string_view path);
/// A TCP port: decimal digits only, 0-65535.
Result<uint16_t> parse_port(std::string_view text);

}  // namespace roboclean
