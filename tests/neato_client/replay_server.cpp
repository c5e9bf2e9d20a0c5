#include "tests/neato_client/replay_server.hpp"

#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <utility>

#include "tests/support/eventually.hpp"

namespace roboclean::neato::testing {

using nlohmann::json;

std::string substitute(std::string text, const Substitutions& subs) {
  for (const auto& [key, value] : subs) {
    for (size_t pos = 0; (pos = text.find(key, pos)) != std::string::npos; pos += value.size())
      text.replace(pos, key.size(), value);
  }
  return text;
}

bool json_matches(const json& expected, const json& actual) {
  if (expected.is_string() && expected.get<std::string>() == "${ANY}") return true;
  if (expected.is_object()) {
    if (!actual.is_object() || actual.size() != expected.size()) return false;
    for (const auto& [k, v] : expected.items())
      if (!actual.contains(k) || !json_matches(v, actual[k])) return false;
    return true;
  }
  if (expected.is_array()) {
    if (!actual.is_array() || actual.size() != expected.size()) return false;
    for (size_t i = 0; i < expected.size(); ++i)
      if (!json_matches(expected[i], actual[i])) return false;
    return true;
  }
  return expected == actual;
}

json load_cassette(const std::string& name) {
  std::ifstream in(std::string(ROBOCLEAN_SOURCE_DIR) + "/tests/neato_client/cassettes/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str(), nullptr, false);
}

ReplayServer::ReplayServer(json cassette, Substitutions subs, const sim::TlsMaterial& tls)
    : cassette_(std::move(cassette)), subs_(std::move(subs)) {
  sim::HttpsOptions options;
  options.threads = 8;
  auto s = sim::HttpsServer::create(tls.cert_pem, tls.key_pem, options);
  if (s) server_ = std::move(*s);
  if (!server_) return;
  auto h = [this](const httplib::Request& req, httplib::Response& res) {
    try {
      handle(req, res);
    } catch (const std::exception& e) {
      std::lock_guard g(mutex_);
      error(std::string("replay server: ") + e.what());
      res.status = 500;
    }
  };
  server_->http().Get(".*", h).Post(".*", h).Put(".*", h).Delete(".*", h);
}

ReplayServer::~ReplayServer() {
  {
    std::lock_guard g(mutex_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  if (server_) server_->stop();
}

bool ReplayServer::start() {
  if (!server_ || !cassette_.is_object()) return false;
  if (!server_->start()) return false;
  std::lock_guard g(mutex_);
  subs_["${BASE_URL}"] = server_->base_url();
  return true;
}

std::vector<std::string> ReplayServer::errors() const {
  std::lock_guard g(mutex_);
  return errors_;
}

std::vector<std::string> ReplayServer::take_errors() {
  std::lock_guard g(mutex_);
  return std::exchange(errors_, {});
}

size_t ReplayServer::remaining() const {
  std::lock_guard g(mutex_);
  return cassette_["interactions"].size() - next_;
}

void ReplayServer::error(std::string message) {
  errors_.push_back(std::move(message));
}

void ReplayServer::check(size_t index, const json& expected, const httplib::Request& req) {
  const std::string at = "interaction " + std::to_string(index) + ": ";
  if (expected.value("method", "") != req.method)
    error(at + "method " + req.method + ", expected " + expected.value("method", ""));
  if (expected.value("path", "") != req.path)
    error(at + "path " + req.path + ", expected " + expected.value("path", ""));
  const json headers = expected.value("headers", json::object());
  for (const auto& [name, value] : headers.items()) {
    const std::string want = substitute(value.get<std::string>(), subs_);
    if (req.get_header_value(name) != want)
      error(at + "header " + name + " is '" + req.get_header_value(name) + "', expected '" + want +
            "'");
  }
  if (expected.contains("body_json")) {
    const json want = json::parse(substitute(expected["body_json"].dump(), subs_));
    const json got = json::parse(req.body, nullptr, false);
    if (!json_matches(want, got)) error(at + "body " + req.body + ", expected " + want.dump());
  } else if (expected.contains("body") &&
             substitute(expected["body"].get<std::string>(), subs_) != req.body) {
    error(at + "body " + req.body + " differs");
  }
  static const std::regex nucleo("^/vendors/[a-z]+/robots/([^/]+)/messages$");
  static const std::regex date(
      "^(Mon|Tue|Wed|Thu|Fri|Sat|Sun), [0-9]{2} (Jan|Feb|Mar|Apr|May|Jun|Jul|Aug|Sep|Oct|Nov|Dec) "
      "[0-9]{4} [0-9]{2}:[0-9]{2}:[0-9]{2} GMT$");
  std::smatch m;
  if (!std::regex_match(req.path, m, nucleo)) return;
  const std::string serial = m[1];
  const json robots = cassette_.value("robots", json::object());
  if (!robots.contains(serial)) return error(at + "no secret for robot " + serial);
  const std::string secret = substitute(robots[serial].get<std::string>(), subs_);
  const std::string d =
      req.has_header("Date") ? req.get_header_value("Date") : req.get_header_value("X-Date");
  if (!std::regex_match(d, date)) error(at + "Date '" + d + "' is not RFC 1123 in English");
  std::string lower = serial;
  for (char& c : lower)
    c = char(std::tolower(static_cast<unsigned char>(c)));
  const std::string want = "NEATOAPP " + sim::hmac_hex(secret, lower + "\n" + d + "\n" + req.body);
  if (req.get_header_value("Authorization") != want) error(at + "bad Nucleo signature");
}

void ReplayServer::handle(const httplib::Request& req, httplib::Response& res) {
  json response;
  {
    std::unique_lock lock(mutex_);
    const json& list = cassette_["interactions"];
    if (next_ >= list.size()) {
      error("unexpected request " + req.method + " " + req.path);
      res.status = 599;
      return;
    }
    const size_t index = next_++;
    const size_t before = errors_.size();
    check(index, list[index]["request"], req);
    if (errors_.size() != before) {
      res.status = 400;
      res.set_content("cassette mismatch", "text/plain");
      return;
    }
    response = list[index]["response"];
    // Scaled as the tests scale the client's timeouts, so that slow stays slow and hung stays hung.
    const auto wait = roboclean::testing::scaled(
        std::chrono::milliseconds(response.value("delay_ms", 0) + response.value("hang_ms", 0)));
    if (wait.count() > 0) stop_cv_.wait_for(lock, wait, [this] { return stopping_; });
  }
  res.status = response.value("status", 200);
  std::string type = "application/json";
  const json headers = response.value("headers", json::object());
  for (const auto& [k, v] : headers.items()) {
    if (k == "Content-Type")
      type = v;
    else
      res.set_header(k.c_str(), v.get<std::string>());
  }
  std::string body = response.contains("body_json") ? response["body_json"].dump()
                                                    : response.value("body", std::string());
  {
    std::lock_guard g(mutex_);
    body = substitute(std::move(body), subs_);
  }
  if (response.contains("truncate_at")) {
    // Promise the whole body, send part of it, drop the connection.
    const size_t cut = response["truncate_at"];
    auto shared = std::make_shared<std::string>(std::move(body));
    res.set_content_provider(shared->size(), type,
                             [shared, cut](size_t, size_t, httplib::DataSink& sink) {
                               sink.write(shared->data(), std::min(cut, shared->size()));
                               return false;
                             });
    return;
  }
  res.set_content(body, type);
}

}  // namespace roboclean::neato::testing
