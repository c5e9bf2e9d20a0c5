// Which Host headers a TCP listener answers (DNS rebinding: a web page whose name an attacker
// re-points at 127.0.0.1 reaches the API with the attacker's name in Host), and which listen
// addresses count as loopback.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace roboclean::api {

// "localhost", "*.localhost", 127.0.0.0/8 and ::1 (as an Endpoint holds them: no brackets).
bool is_loopback_host(std::string_view host);

class HostCheck {
 public:
  // Loopback names, IP literals and @p names (listen hosts, [api] allowed_hosts) pass.
  explicit HostCheck(std::vector<std::string> names);
  // @p header is the Host header as sent: "name", "name:port", "[v6]:port".
  bool allows(std::string_view header) const;

 private:
  std::vector<std::string> names_;  // lower case
};

}  // namespace roboclean::api
