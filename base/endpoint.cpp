#include "base/endpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>

namespace roboclean {
namespace {

constexpr std::string_view kUnixPrefix = "unix:";
// "[" + the longest host + "]:" + five digits, with room to spare.
constexpr size_t kMaxEndpointText = 512;

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '-' || c == '_';
}

// Inside brackets: hex digits and colons, an embedded IPv4 tail, a "%zone" suffix.
bool is_ipv6_char(char c) {
  return is_name_char(c) || c == ':' || c == '%';
}

Result<std::string> parse_host(std::string_view host) {
  if (host.empty()) return fail(Errc::Invalid, "the host is empty");
  if (host.front() == '[') {
    if (host.size() < 2 || host.back() != ']') {
      return fail(Errc::Invalid, "an IPv6 address needs its closing bracket: [::1]:PORT");
    }
    std::string_view inner = host.substr(1, host.size() - 2);
    if (inner.empty()) return fail(Errc::Invalid, "the host is empty");
    if (inner.find(':') == std::string_view::npos ||
        !std::all_of(inner.begin(), inner.end(), is_ipv6_char)) {
      return fail(Errc::Invalid, fmt::format("\"{}\" is not an IPv6 address", inner));
    }
    return std::string(inner);
  }
  if (host.find(':') != std::string_view::npos) {
    return fail(Errc::Invalid, "an IPv6 address goes in brackets: [::1]:PORT");
  }
  if (host.size() > kMaxHostName) {
    return fail(Errc::Invalid, fmt::format("the host is {} characters long (at most {})",
                                           host.size(), kMaxHostName));
  }
  if (!std::all_of(host.begin(), host.end(), is_name_char)) {
    return fail(Errc::Invalid, "the host may hold only letters, digits, '.', '-' and '_'");
  }
  return std::string(host);
}

}  // namespace

Endpoint Endpoint::tcp(std::string host, uint16_t port) {
  Endpoint e;
  e.kind = Kind::Tcp;
  e.host = std::move(host);
  e.port = port;
  return e;
}

Endpoint Endpoint::unix_socket(std::string path) {
  Endpoint e;
  e.kind = Kind::UnixSocket;
  e.path = std::move(path);
  return e;
}

std::string Endpoint::to_string() const {
  if (kind == Kind::UnixSocket) return std::string(kUnixPrefix) + path;
  return host.find(':') != std::string::npos ? fmt::format("[{}]:{}", host, port)
                                             : fmt::format("{}:{}", host, port);
}

std::string Endpoint::url() const {
  return kind == Kind::UnixSocket ? to_string() : "http://" + to_string();
}

Result<uint16_t> parse_port(std::string_view text) {
  if (text.empty()) return fail(Errc::Invalid, "the port is missing");
  if (!std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return fail(Errc::Invalid, fmt::format("port \"{}\" is not a number", text));
  }
  if (text.size() > 5) return fail(Errc::Invalid, "the port is out of range 0-65535");
  unsigned value = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value > 65535) {
    return fail(Errc::Invalid, fmt::format("port {} is out of range 0-65535", text));
  }
  return static_cast<uint16_t>(value);
}

Result<Endpoint> parse_socket_path(std::string_view path) {
  if (path.empty()) return fail(Errc::Invalid, "the socket path is empty");
  if (path.find('\0') != std::string_view::npos) {
    return fail(Errc::Invalid, "the socket path holds a NUL byte");
  }
  if (path.size() > kMaxSocketPath) {
    return fail(Errc::Invalid, fmt::format("the socket path is {} characters long (at most {})",
                                           path.size(), kMaxSocketPath));
  }
  return Endpoint::unix_socket(std::string(path));
}

Result<Endpoint> parse_endpoint(std::string_view text) {
  if (text.starts_with(kUnixPrefix)) return parse_socket_path(text.substr(kUnixPrefix.size()));
  if (text.empty()) return fail(Errc::Invalid, "empty: expected HOST:PORT or unix:PATH");
  if (text.size() > kMaxEndpointText) {
    return fail(Errc::Invalid, fmt::format("{} characters long: an address is at most {}",
                                           text.size(), kMaxEndpointText));
  }
  if (text.find("://") != std::string_view::npos) {
    return fail(Errc::Invalid, "a URL, not an address: write HOST:PORT or unix:PATH");
  }
  auto colon = text.rfind(':');
  // A bracketed IPv6 address without a port ends in ']'; its last colon is inside.
  if (colon == std::string_view::npos || (text.front() == '[' && text.back() == ']')) {
    return fail(Errc::Invalid, "no port: expected HOST:PORT or unix:PATH");
  }
  auto host = parse_host(text.substr(0, colon));
  if (!host) return std::unexpected(host.error());
  auto port = parse_port(text.substr(colon + 1));
  if (!port) return std::unexpected(port.error());
  return Endpoint::tcp(std::move(*host), *port);
}

}  // namespace roboclean
