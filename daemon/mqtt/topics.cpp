#include "daemon/mqtt/topics.hpp"

namespace roboclean::mqtt_bridge {

std::string slug(std::string_view name) {
  std::string out;
  out.reserve(name.size());
  for (unsigned char c : name) {
    bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                c == '_' || c == '-';
    out.push_back(keep ? char(c) : '_');
  }
  return out.empty() ? "_" : out;
}

bool is_reply_topic(std::string_view topic, std::string_view v1_root, std::string_view discovery) {
  if (topic.empty() || topic.size() > 256) return false;
  if (topic.find_first_of(std::string_view("+#\0", 3)) != std::string_view::npos) return false;
  if (topic.front() == '$') return false;
  auto under = [&](std::string_view root) {
    return !root.empty() &&
           (topic == root ||
            (topic.starts_with(root) && topic.size() > root.size() && topic[root.size()] == '/'));
  };
  if (under(discovery)) return false;
  if (under(v1_root)) return topic.substr(v1_root.size()).starts_with("/replies/");
  return true;
}

}  // namespace roboclean::mqtt_bridge
