#include "daemon/api/host_check.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>

namespace roboclean::api {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::ranges::transform(out, out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return ::inet_pton(AF_INET, s.c_str(), &a) == 1;
}

bool is_ipv6(const std::string& s) {
  in6_addr a{};
  return ::inet_pton(AF_INET6, s.c_str(), &a) == 1;
}

// The name part of a Host header: "[::1]:8377" -> "::1", "a.b:80" -> "a.b"; "" when malformed.
std::string host_name(std::string_view header) {
  if (header.starts_with('[')) {
    auto close = header.find(']');
    if (close == std::string_view::npos) return "";
    std::string_view rest = header.substr(close + 1);
    if (!rest.empty() && !rest.starts_with(':')) return "";
    return lower(header.substr(1, close - 1));
  }
  auto colon = header.find(':');
  return lower(header.substr(0, colon));
}

}  // namespace

bool is_loopback_host(std::string_view host) {
  std::string h = lower(host);
  if (h == "localhost" || h.ends_with(".localhost") || h == "::1") return true;
  return is_ipv4(h) && h.starts_with("127.");
}

HostCheck::HostCheck(std::vector<std::string> names) {
  for (auto& n : names)
    names_.push_back(lower(n));
}

bool HostCheck::allows(std::string_view header) const {
  std::string name = host_name(header);
  if (name.empty()) return false;
  // A literal address cannot be re-pointed by DNS, so it is no rebinding; a browser on another
  // machine that types our address in is a remote client, which allow_remote decides about.
  if (is_loopback_host(name) || is_ipv4(name) || is_ipv6(name)) return true;
  return std::ranges::find(names_, name) != names_.end();
}

}  // namespace roboclean::api
