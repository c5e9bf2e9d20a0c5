// Where and how MosquittoLink connects: the broker's URL, parsed, and the session's options.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "base/result.hpp"
#include "base/time.hpp"

namespace roboclean::mqtt {

struct BrokerAddress {
  std::string host;
  int port = 1883;
  bool tls = false;
  friend bool operator==(const BrokerAddress&, const BrokerAddress&) = default;
};

/// "mqtt://host[:port]" (1883) or "mqtts://host[:port]" (8883); IPv6 hosts in brackets.
Result<BrokerAddress> parse_broker_url(std::string_view url);

struct LinkOptions {
  BrokerAddress broker;
  std::string client_id = "robocleand";
  std::string username;  ///< "" for none
  std::string password;  ///< never logged
  std::string ca_file;   ///< mqtts: "" trusts the system's CAs
  std::string cert_file, key_file;
  Duration keepalive{30'000};
  /// The availability topic: "online" (retained) once connected, "offline" by the last will and
  /// by a clean stop.
  std::string availability_topic;
  size_t outbox_capacity = 20'000;
  Duration backoff_min{1'000}, backoff_max{60'000};
};

}  // namespace roboclean::mqtt
