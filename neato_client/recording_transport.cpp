#include "neato_client/recording_transport.hpp"

#include <fstream>
#include <functional>
#include <regex>

namespace roboclean::neato {

using nlohmann::json;

RecordingTransport::RecordingTransport(HttpTransport& inner,
                                       std::vector<std::pair<std::string, std::string>> secrets)
    : inner_(inner), secrets_(std::move(secrets)) {
  std::erase_if(secrets_, [](const auto& s) { return s.first.empty(); });
}

std::string RecordingTransport::censor(std::string text) const {
  for (const auto& [value, placeholder] : secrets_) {
    for (size_t pos = 0; (pos = text.find(value, pos)) != std::string::npos;
         pos += placeholder.size())
      text.replace(pos, value.size(), placeholder);
  }
  return text;
}

json RecordingTransport::censor_json(const json& value) const {
  if (value.is_string()) return censor(value.get<std::string>());
  json out = value;
  if (value.is_object() || value.is_array())
    for (auto& [k, v] : out.items())
      v = censor_json(v);
  if (out.is_object()) {
    // Pre-signed S3 links carry credentials of their own; the login's device token is random.
    for (const char* key : {"url", "raw_floor_map_url", "proof_of_purchase_url"})
      if (out.contains(key) && out[key].is_string()) out[key] = "${URL}";
    if (out.contains("token") && out.contains("platform")) out["token"] = "${ANY}";
  }
  return out;
}

void RecordingTransport::learn(const json& reply) {
  auto add = [&](const json& v, std::string placeholder) {
    if (!v.is_string() || v.get<std::string>().empty()) return;
    for (const auto& s : secrets_)
      if (s.first == v.get<std::string>()) return;
    secrets_.emplace_back(v.get<std::string>(), std::move(placeholder));
  };
  if (reply.is_object() && reply.contains("access_token"))
    add(reply["access_token"], "${ACCESS_TOKEN}");
  if (!reply.is_array()) return;
  for (const auto& r : reply) {
    if (!r.is_object() || !r.contains("serial") || !r["serial"].is_string()) continue;
    const std::string placeholder = "${SECRET_KEY_" + std::to_string(robots_.size() + 1) + "}";
    if (r.contains("secret_key") && !robots_.contains(r["serial"].get<std::string>())) {
      add(r["secret_key"], placeholder);
      robots_[r["serial"].get<std::string>()] = placeholder;
    }
    if (r.contains("nucleo_url")) add(r["nucleo_url"], "${BASE_URL}");
  }
}

Result<HttpResponse> RecordingTransport::perform(const HttpRequest& request) {
  auto r = inner_.perform(request);
  std::lock_guard g(mutex_);
  const size_t scheme = request.url.find("://");
  const size_t slash = request.url.find('/', scheme == std::string::npos ? 0 : scheme + 3);
  std::string path = slash == std::string::npos ? "/" : request.url.substr(slash);
  json req = {{"method", request.method}, {"path", path}, {"headers", json::object()}};
  for (const auto& [k, v] : request.headers) {
    // Date and Authorization are checked by rule on replay (format, recomputed signature).
    if (k == "Authorization" && v.starts_with("NEATOAPP")) continue;
    if (k == "Date" || k == "X-Date") continue;
    req["headers"][k] = censor(v);
  }
  json body = json::parse(request.body, nullptr, false);
  if (!request.body.empty())
    req[body.is_discarded() ? "body" : "body_json"] =
        body.is_discarded() ? json(censor(request.body)) : censor_json(body);
  json resp;
  if (r) {
    json reply = json::parse(r->body, nullptr, false);
    if (!reply.is_discarded()) learn(reply);
    resp = {{"status", r->status}, {"headers", json::object()}};
    const std::string type = r->header("content-type");
    if (!type.empty()) resp["headers"]["Content-Type"] = type;
    if (reply.is_discarded())
      resp["body"] = censor(r->body);
    else
      resp["body_json"] = censor_json(reply);
  } else {
    resp = {{"transport_error", censor(r.error().message)}};
  }
  interactions_.push_back({{"request", req}, {"response", resp}});
  return r;
}

json RecordingTransport::cassette(const std::string& description) const {
  std::lock_guard g(mutex_);
  // Secrets learnt late (a token in the last reply) are scrubbed from earlier entries too.
  return json{{"version", 1},
              {"description", description},
              {"robots", robots_},
              {"interactions", censor_json(interactions_)}};
}

Result<void> RecordingTransport::write(const std::string& path,
                                       const std::string& description) const {
  const json c = cassette(description);
  if (auto problems = scan_cassette_for_secrets(c); !problems.empty())
    return fail(Errc::Invalid, "refusing to write " + path + ": " + problems.front());
  std::ofstream out(path);
  out << c.dump(1) << "\n";
  if (!out) return fail(Errc::Io, path + ": cannot write");
  return {};
}

std::vector<std::string> scan_cassette_for_secrets(const json& cassette) {
  static const std::regex hex32("[0-9A-Fa-f]{32,}");
  static const std::regex email("[A-Za-z0-9._%+-]+@[A-Za-z0-9.-]+\\.[A-Za-z]{2,}");
  static const std::regex placeholder(
      "^(\\$\\{[A-Z0-9_]+\\}|Bearer \\$\\{[A-Z_]+\\}|Token "
      "token=\\$\\{[A-Z_]+\\})$");
  std::vector<std::string> problems;
  std::function<void(const json&, const std::string&)> walk = [&](const json& v,
                                                                  const std::string& where) {
    if (v.is_object() || v.is_array()) {
      for (const auto& [k, child] : v.items()) {
        const std::string at = where + "/" + k;
        static const std::vector<std::string> kSecretKeys = {
            "password",      "access_token", "secret_key", "token",        "email",
            "Authorization", "Cookie",       "Set-Cookie", "refresh_token"};
        for (const auto& s : kSecretKeys)
          if (v.is_object() && k == s &&
              !(child.is_string() && std::regex_match(child.get<std::string>(), placeholder)))
            problems.push_back(at + ": '" + k + "' is not a placeholder");
        walk(child, at);
      }
    } else if (v.is_string()) {
      const std::string s = v;
      if (std::regex_search(s, hex32)) problems.push_back(where + ": looks like a key or token");
      if (std::regex_search(s, email)) problems.push_back(where + ": contains an e-mail address");
    }
  };
  walk(cassette, "");
  return problems;
}

}  // namespace roboclean::neato
