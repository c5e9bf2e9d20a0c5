#include "neato_client/beehive_client.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

namespace roboclean::neato {
namespace {

using nlohmann::json;

constexpr const char* kAccept = "application/vnd.neato.beehive.v1+json";

Result<json> parse_json_body(const HttpResponse& r, const std::string& what) {
  if (r.header("content-type").find("json") == std::string::npos)
    return fail(Errc::Protocol, fmt::format("{}: reply has content type '{}', expected JSON", what,
                                            r.header("content-type")));
  json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded())
    return fail(Errc::Protocol,
                fmt::format("{}: reply is not valid JSON ({} bytes)", what, r.body.size()));
  return j;
}

Result<std::string> required_string(const json& o, const char* key, size_t index) {
  auto it = o.find(key);
  if (it == o.end() || !it->is_string())
    return fail(Errc::Protocol,
                fmt::format("robot list entry {}: field '{}': expected string, got {}", index, key,
                            it == o.end() ? "nothing" : it->type_name()));
  return it->get<std::string>();
}

}  // namespace

std::string join_url(std::string_view base, std::string_view path) {
  std::string out(base);
  while (!out.empty() && out.back() == '/')
    out.pop_back();
  while (!path.empty() && path.front() == '/')
    path.remove_prefix(1);
  out.push_back('/');
  out.append(path);
  return out;
}

BeehiveClient::BeehiveClient(const NeatoBackendConfig& config, HttpTransport& transport,
                             Environment& env)
    : config_(config), transport_(transport), env_(env) {}

uint64_t BeehiveClient::login_count() const {
  std::lock_guard g(mutex_);
  return logins_;
}

Result<void> BeehiveClient::login_locked() {
  if (failed_at_ && env_.steady_now() - *failed_at_ < config_.retry.login_cooldown)
    return std::unexpected(login_error_);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string device_token;
  for (int i = 0; i < 8; ++i) {  // 64 random bytes, as pybotvac
    uint64_t bits = env_.random();
    for (int j = 0; j < 8; ++j, bits >>= 8) {
      device_token.push_back(kHex[(bits >> 4) & 15]);
      device_token.push_back(kHex[bits & 15]);
    }
  }
  const std::string body = json{
      {"email", config_.email},
      {"password", config_.password},
      {"platform", "ios"},
      {"token", device_token}}.dump();
  ++logins_;
  auto build = [&] {
    return HttpRequest{"POST",
                       join_url(config_.beehive_url, "sessions"),
                       {{"Accept", kAccept}, {"Content-Type", "application/json"}},
                       body,
                       "beehive"};
  };
  auto result = [&]() -> Result<void> {
    auto r = perform_with_retry(transport_, build, config_.retry, env_, &hold_off_);
    if (!r) return fail(r.error().code, "Beehive login: " + r.error().message);
    if (r->status == 401 || r->status == 403)
      return fail(Errc::Rejected, fmt::format("Beehive login refused (HTTP {}): check the email "
                                              "and password credentials",
                                              r->status));
    if (r->status < 200 || r->status > 202)
      return fail(Errc::Protocol, fmt::format("Beehive login: HTTP {}", r->status));
    auto j = parse_json_body(*r, "Beehive login");
    if (!j) return std::unexpected(j.error());
    auto it = j->find("access_token");
    if (!j->is_object() || it == j->end() || !it->is_string() || it->get<std::string>().empty())
      return fail(Errc::Protocol, "Beehive login: reply has no access_token");
    session_ = it->get<std::string>();
    ++generation_;
    return {};
  }();
  if (!result) {
    failed_at_ = env_.steady_now();
    login_error_ = result.error();
    spdlog::warn("neato: {}", result.error().message);
  } else {
    failed_at_.reset();
    spdlog::info("neato: logged in to Beehive");
  }
  return result;
}

Result<std::string> BeehiveClient::authorization(uint64_t& generation) {
  std::lock_guard g(mutex_);
  if (config_.auth == AuthMode::Token) {
    generation = 0;
    return "Bearer " + config_.token;
  }
  if (session_.empty()) {
    if (auto r = login_locked(); !r) return std::unexpected(r.error());
  }
  generation = generation_;
  return "Token token=" + session_;
}

void BeehiveClient::drop_session(uint64_t generation) {
  std::lock_guard g(mutex_);
  // Only the first caller to see a refused session drops it; the others reuse the new one.
  if (generation == generation_) session_.clear();
}

Result<HttpResponse> BeehiveClient::get(const std::string& path) {
  Result<HttpResponse> r = fail(Errc::Transport, "not sent");
  for (int attempt = 0; attempt < 2; ++attempt) {
    uint64_t generation = 0;
    auto auth = authorization(generation);
    if (!auth) return std::unexpected(auth.error());
    auto build = [&] {
      return HttpRequest{"GET",
                         join_url(config_.beehive_url, path),
                         {{"Accept", kAccept}, {"Authorization", *auth}},
                         "",
                         "beehive"};
    };
    r = perform_with_retry(transport_, build, config_.retry, env_, &hold_off_);
    if (!r) return fail(r.error().code, "Beehive " + path + ": " + r.error().message);
    if (r->status != 401 && r->status != 403) break;
    if (config_.auth == AuthMode::Token)
      return fail(Errc::Rejected,
                  fmt::format("Beehive refused the access token (HTTP {}): renew it", r->status));
    drop_session(generation);
    if (attempt == 1) {
      // A brand-new session refused too: stop logging in until the cooldown has passed.
      std::lock_guard g(mutex_);
      failed_at_ = env_.steady_now();
      login_error_ = Error{Errc::Rejected,
                           fmt::format("Beehive refused a fresh session (HTTP {})", r->status)};
      return std::unexpected(login_error_);
    }
  }
  if (r->status < 200 || r->status > 202)
    return fail(is_transient(r) ? Errc::Transport : Errc::Protocol,
                fmt::format("Beehive {}: HTTP {}", path, r->status));
  return r;
}

Result<std::vector<NeatoRobot>> BeehiveClient::robots() {
  auto r = get("users/me/robots");
  if (!r) return std::unexpected(r.error());
  auto j = parse_json_body(*r, "Beehive robot list");
  if (!j) return std::unexpected(j.error());
  if (!j->is_array()) return fail(Errc::Protocol, "Beehive robot list: expected an array");
  std::vector<NeatoRobot> out;
  for (size_t i = 0; i < j->size(); ++i) {
    const json& o = (*j)[i];
    if (!o.is_object()) {
      spdlog::warn("neato: robot list entry {} is {}, skipped", i, o.type_name());
      continue;
    }
    // The official SDKs ignore robots that are not linked to the account.
    if (!o.contains("linked_at") || o["linked_at"].is_null()) continue;
    NeatoRobot robot;
    auto serial = required_string(o, "serial", i);
    // A robot without a nickname ("name": null) is still a robot: it goes by its serial.
    auto name = o.contains("name") && o.find("name")->is_null() && serial
                    ? Result<std::string>(*serial)
                    : required_string(o, "name", i);
    auto secret = required_string(o, "secret_key", i);
    auto nucleo = config_.nucleo_url.empty() ? required_string(o, "nucleo_url", i)
                                             : Result<std::string>(config_.nucleo_url);
    for (auto* f : {&serial, &name, &secret, &nucleo}) {
      if (!*f) {
        spdlog::warn("neato: {}; robot skipped", f->error().message);
        break;
      }
    }
    if (!serial || !name || !secret || !nucleo) continue;
    robot.serial = *serial;
    robot.name = *name;
    robot.secret_key = *secret;
    robot.nucleo_url = *nucleo;
    if (auto m = o.find("model"); m != o.end() && m->is_string()) robot.model = *m;
    if (auto t = o.find("traits"); t != o.end() && t->is_array())
      for (const auto& v : *t)
        if (v.is_string()) robot.traits.push_back(v);
    out.push_back(std::move(robot));
  }
  return out;
}

Result<std::vector<PersistentMap>> BeehiveClient::persistent_maps(const std::string& serial) {
  auto r = get("users/me/robots/" + serial + "/persistent_maps");
  if (!r) return std::unexpected(r.error());
  auto j = parse_json_body(*r, "Beehive persistent maps of " + serial);
  if (!j) return std::unexpected(j.error());
  if (!j->is_array())
    return fail(Errc::Protocol, "Beehive persistent maps of " + serial + ": expected an array");
  std::vector<PersistentMap> out;
  for (const json& m : *j) {
    if (!m.is_object()) continue;
    auto id = m.find("id");
    if (id == m.end()) continue;
    PersistentMap map;
    // pybotvac accepts integer ids too.
    if (id->is_string())
      map.id = id->get_ref<const std::string&>();
    else if (id->is_number_integer())
      map.id = id->dump();
    else
      continue;
    if (auto n = m.find("name"); n != m.end() && n->is_string()) map.name = *n;
    out.push_back(std::move(map));
  }
  return out;
}

}  // namespace roboclean::neato
