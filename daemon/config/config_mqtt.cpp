// [mqtt]: the plant's broker, Home Assistant discovery and the topic tree's prefix.
#include <fmt/format.h>
#include <sys/stat.h>

#include "daemon/api/host_check.hpp"
#include "daemon/config/config_sections.hpp"

namespace roboclean::config {
namespace {

// Why @p prefix cannot start a topic tree, or nullopt.
std::optional<std::string> topic_prefix_problem(const std::string& prefix) {
  if (prefix.empty()) return "empty";
  if (prefix.size() > 100) return "longer than 100 bytes";
  if (prefix.find_first_of(std::string_view("+#\0", 3)) != std::string::npos)
    return "+, # and NUL are wildcards or not allowed in a topic";
  if (prefix.front() == '$') return "topics starting with $ are the broker's";
  if (prefix.front() == '/' || prefix.back() == '/') return "no leading or trailing /";
  if (prefix.find("//") != std::string::npos) return "an empty level (//)";
  return std::nullopt;
}

void check_file(Section& s, std::string_view key, const std::string& path) {
  struct stat st {};
  if (!path.empty() && (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)))
    s.error(key, fmt::format("{}: not a readable file", path));
}

void parse_broker(Section& s, MqttSettings& m) {
  m.allow_plaintext = s.boolean("allow_plaintext").value_or(false);
  auto url = s.string("broker");
  if (!url) {
    s.error("broker", "missing (e.g. \"mqtt://127.0.0.1:1883\" or \"mqtts://broker.plant:8883\")");
    return;
  }
  m.broker_url = *url;
  auto broker = mqtt::parse_broker_url(*url);
  if (!broker) {
    s.error("broker", fmt::format("\"{}\": {}", *url, broker.error().message));
    return;
  }
  m.broker = *broker;
  if (!m.broker.tls && !m.allow_plaintext && !api::is_loopback_host(m.broker.host)) {
    s.error("broker",
            fmt::format("\"{}\" is not on this machine and mqtt:// is plain text: the password "
                        "and every command would cross the network readable; use mqtts:// or set "
                        "mqtt.allow_plaintext = true",
                        *url));
  }
}

}  // namespace

void parse_mqtt(Section s, const Environment& env, DaemonConfig& c) {
  if (!s.present()) return;
  MqttSettings& m = c.mqtt;
  m.enabled = true;
  parse_broker(s, m);
  if (auto id = s.string("client_id")) {
    if (id->empty() || id->size() > 64 ||
        id->find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
            std::string::npos) {
      s.error("client_id",
              "1 to 64 of A-Z a-z 0-9 _ - (it is also the entities' unique-id prefix)");
    }
    m.client_id = *id;
  }
  if (auto u = s.string("username")) {
    if (u->empty() || u->size() > 256) s.error("username", "1 to 256 bytes");
    m.username = *u;
  }
  m.password_ref = secret_ref(s, "password", false);
  if (!m.password_ref.credential.empty() || !m.password_ref.file.empty()) {
    if (m.username.empty()) s.error("username", "missing: a password needs a username");
    m.password = resolve(s, "password", m.password_ref, env);
  }
  for (auto [key, field] : {std::pair{"ca_file", &m.ca_file}, std::pair{"cert_file", &m.cert_file},
                            std::pair{"key_file", &m.key_file}}) {
    if (auto f = s.file_path(key)) {
      *field = *f;
      check_file(s, key, *f);
      if (!m.broker.tls && !f->empty()) s.error(key, "only with an mqtts:// broker");
    }
  }
  if (m.cert_file.empty() != m.key_file.empty()) {
    s.error(m.cert_file.empty() ? "cert_file" : "key_file",
            "a client certificate needs both cert_file and key_file");
  }
  if (auto p = s.string("topic_prefix")) {
    if (auto problem = topic_prefix_problem(*p)) s.error("topic_prefix", *problem);
    m.topic_prefix = *p;
  }
  if (auto p = s.string("discovery_prefix")) {
    if (auto problem = topic_prefix_problem(*p); problem && !p->empty()) {
      s.error("discovery_prefix", *problem + " (\"\" turns discovery off)");
    }
    m.discovery_prefix = *p;
  }
  if (auto k = s.duration("keepalive", Duration{5'000})) {
    if (*k > Duration{65'535'000}) s.error("keepalive", "at most 65535s (MQTT's limit)");
    if (k->count() % 1000 != 0) s.error("keepalive", "whole seconds (MQTT counts in seconds)");
    m.keepalive = *k;
  }
  s.reject_unknown();
}

}  // namespace roboclean::config
