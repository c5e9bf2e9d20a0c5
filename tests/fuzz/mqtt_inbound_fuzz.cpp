// A message from the broker: topic, payload, Response Topic and Correlation Data (parts split by
// the record separator; a fifth part "r" marks it retained). Any bytes must give an answer,
// never an exception; a body handed to the control API is a JSON object, and a reply never goes
// to a topic of ours or with a wildcard.
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "daemon/mqtt/inbound.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roboclean;
  static const mqtt_bridge::Topics topics{"roboclean/v1", "homeassistant", "plant"};
  auto parts = fuzz::split_parts(fuzz::as_text(data, size));
  mqtt::InMessage m;
  m.topic = std::string(parts[0]);
  if (parts.size() > 1) m.payload = std::string(parts[1]);
  if (parts.size() > 2) m.response_topic = std::string(parts[2]);
  if (parts.size() > 3) m.correlation = std::string(parts[3]);
  m.retained = parts.size() > 4 && parts[4] == "r";
  mqtt_bridge::Inbound in = mqtt_bridge::parse_inbound(topics, m);
  if (!in.body.empty()) {
    auto body = nlohmann::json::parse(in.body, nullptr, false);
    if (body.is_discarded() || !body.is_object()) std::abort();
  }
  if (!in.reply_to.empty() &&
      !mqtt_bridge::is_reply_topic(in.reply_to, topics.root, topics.discovery))
    std::abort();
  return 0;
}
