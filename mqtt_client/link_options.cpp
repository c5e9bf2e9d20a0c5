#include "mqtt_client/link_options.hpp"

#include <fmt/format.h>

#include <charconv>

namespace roboclean::mqtt {

Result<BrokerAddress> parse_broker_url(std::string_view url) {
  BrokerAddress a;
  std::string_view rest;
  if (url.starts_with("mqtt://")) {
    rest = url.substr(7);
  } else if (url.starts_with("mqtts://")) {
    rest = url.substr(8);
    a.tls = true;
    a.port = 8883;
  } else {
    return fail(Errc::Invalid, "not mqtt://HOST[:PORT] or mqtts://HOST[:PORT]");
  }
  if (!rest.empty() && rest.back() == '/') rest.remove_suffix(1);
  std::string_view port;
  if (rest.starts_with("[")) {
    auto close = rest.find(']');
    if (close == std::string_view::npos) return fail(Errc::Invalid, "unclosed [ in the host");
    a.host = std::string(rest.substr(1, close - 1));
    rest = rest.substr(close + 1);
    if (rest.starts_with(":")) {
      port = rest.substr(1);
    } else if (!rest.empty()) {
      return fail(Errc::Invalid, "text after the host");
    }
  } else {
    auto colon = rest.find(':');
    a.host = std::string(rest.substr(0, colon));
    if (colon != std::string_view::npos) port = rest.substr(colon + 1);
  }
  if (a.host.empty()) return fail(Errc::Invalid, "no host");
  if (a.host.find_first_of("/@?# ") != std::string::npos) {
    return fail(Errc::Invalid, fmt::format("\"{}\" is not a host name", a.host));
  }
  if (!port.empty() || url.ends_with(":")) {
    int p = 0;
    auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
    if (ec != std::errc() || end != port.data() + port.size() || p < 1 || p > 65535) {
      return fail(Errc::Invalid, fmt::format("\"{}\" is not a port (1-65535)", port));
    }
    a.port = p;
  }
  return a;
}

}  // namespace roboclean::mqtt
