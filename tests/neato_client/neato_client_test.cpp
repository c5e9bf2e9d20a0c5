#include "neato_client/neato_client.hpp"

#include <gtest/gtest.h>

#include "neato_client/signing.hpp"
#include "tests/neato_client/test_support.hpp"

namespace roboclean::neato {
namespace {

using nlohmann::json;
using testing::FakeEnv;
using testing::FakeTransport;
using testing::header_of;
using testing::json_response;

constexpr const char* kSerial = "OPS01234-0123456789AB";
constexpr const char* kSecret = "5EC2E7K3Y0123456789ABCDEF0123456";
constexpr const char* kPassword = "pa55-w0rd-never-logged";
constexpr const char* kSession = "sess-10n-t0ken-never-logged";

json state(int st, int action, const std::string& house = "basic-4") {
  return {{"version", 1},
          {"reqId", "1"},
          {"result", "ok"},
          {"data", json::object()},
          {"state", st},
          {"action", action},
          {"details", {{"isDocked", st == 1}, {"isCharging", false}, {"charge", 90}}},
          {"availableCommands", {{"start", st == 1}, {"stop", st == 2}}},
          {"availableServices", {{"houseCleaning", house}, {"maps", "basic-2"}}}};
}

// A scripted cloud: Beehive login and robot list, and Nucleo commands answered by `robot`.
struct FakeCloud {
  std::function<HttpResponse(const std::string& cmd, const json& body)> robot =
      [](const std::string&, const json&) { return json_response(200, state(1, 0)); };
  std::function<HttpResponse()> login = [] {
    return json_response(200, {{"access_token", kSession}});
  };
  std::function<HttpResponse(const HttpRequest&)> list = [](const HttpRequest&) {
    return json_response(200, json::array({{{"serial", kSerial},
                                            {"name", "Robbie"},
                                            {"model", "BotVacD7Connected"},
                                            {"secret_key", kSecret},
                                            {"linked_at", "2024-01-01T00:00:00Z"},
                                            {"nucleo_url", "https://nucleo.test:4443"}}}));
  };
  std::vector<std::string> bad_signatures;

  Result<HttpResponse> operator()(const HttpRequest& r) {
    if (r.url.ends_with("/sessions")) return login();
    if (r.url.ends_with("/users/me/robots")) return list(r);
    if (r.url.find("/messages") != std::string::npos) {
      const std::string expected =
          "NEATOAPP " + nucleo_signature(kSerial, header_of(r, "Date"), r.body, kSecret);
      if (header_of(r, "Authorization") != expected) bad_signatures.push_back(r.body);
      json body = json::parse(r.body);
      return robot(body["cmd"], body);
    }
    return json_response(404, {{"message", "no route"}});
  }
};

class NeatoClientTest : public ::testing::Test {
 protected:
  NeatoClientTest() {
    config.beehive_url = "https://beehive.test/";
    config.email = "ops@example.com";
    config.password = kPassword;
    config.retry.max_attempts = 3;
  }
  NeatoClient& client() {
    if (!client_) {
      transport.set_handler([this](const HttpRequest& r) { return cloud(r); });
      client_ = std::make_unique<NeatoClient>(config, transport, env.env());
    }
    return *client_;
  }
  NeatoBackendConfig config;
  FakeCloud cloud;
  FakeTransport transport;
  FakeEnv env;
  testing::LogCapture log;
  std::unique_ptr<NeatoClient> client_;
};

TEST_F(NeatoClientTest, LogsInListsRobotsAndPollsWithSignedMessages) {
  auto robots = client().discover();
  ASSERT_TRUE(robots) << robots.error().message;
  ASSERT_EQ(robots->size(), 1u);
  EXPECT_EQ((*robots)[0].id, 1);
  EXPECT_EQ((*robots)[0].name, "Robbie");
  auto s = client().state(1);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->status.state, RobotState::Idle);
  EXPECT_TRUE(cloud.bad_signatures.empty());

  auto reqs = transport.requests();
  ASSERT_EQ(reqs.size(), 3u);
  json login = json::parse(reqs[0].body);
  EXPECT_EQ(login["email"], "ops@example.com");
  EXPECT_EQ(login["platform"], "ios");
  EXPECT_EQ(login["token"].get<std::string>().size(), 128u);
  EXPECT_EQ(header_of(reqs[1], "Authorization"), std::string("Token token=") + kSession);
  EXPECT_EQ(header_of(reqs[1], "Accept"), "application/vnd.neato.beehive.v1+json");
  EXPECT_EQ(reqs[2].url,
            std::string("https://nucleo.test:4443/vendors/neato/robots/") + kSerial + "/messages");
  EXPECT_EQ(reqs[2].body, R"({"cmd":"getRobotState","reqId":"1"})");
  EXPECT_EQ(header_of(reqs[2], "Date"), "Wed, 08 Apr 2026 12:00:00 GMT");
  EXPECT_EQ(header_of(reqs[2], "Accept"), "application/vnd.neato.nucleo.v1");
  EXPECT_EQ(reqs[2].channel, std::string("nucleo:") + kSerial);
}

TEST_F(NeatoClientTest, BearerTokenModeNeverLogsIn) {
  config.auth = AuthMode::Token;
  config.token = "0auth-t0ken-never-logged";
  ASSERT_TRUE(client().discover());
  EXPECT_EQ(transport.count("/sessions"), 0u);
  EXPECT_EQ(header_of(transport.requests()[0], "Authorization"), "Bearer 0auth-t0ken-never-logged");
  // A refused token cannot be renewed here: a clear error, no retry storm.
  cloud.list = [](const HttpRequest&) { return json_response(401, {{"message", "expired"}}); };
  auto r = client().discover();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
  EXPECT_EQ(transport.count("/users/me/robots"), 2u);
}

TEST_F(NeatoClientTest, ReLogsInOnceOn401) {
  int calls = 0;
  cloud.list = [&](const HttpRequest& r) {
    ++calls;
    if (calls == 1) return json_response(401, {{"message", "session expired"}});
    return FakeCloud{}.list(r);
  };
  ASSERT_TRUE(client().discover());
  EXPECT_EQ(client().login_count(), 2u);
}

TEST_F(NeatoClientTest, NoLoginStormWhenBeehiveKeepsRefusing) {
  cloud.list = [](const HttpRequest&) { return json_response(403, {{"message", "no"}}); };
  for (int i = 0; i < 5; ++i) {
    auto r = client().discover();
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::Rejected);
  }
  // One login, one re-login; then nothing until the cooldown has passed.
  EXPECT_EQ(client().login_count(), 2u);
  env.now += config.retry.login_cooldown;
  EXPECT_FALSE(client().discover());
  EXPECT_EQ(client().login_count(), 4u);
}

TEST_F(NeatoClientTest, BadPasswordWaitsForTheCooldown) {
  cloud.login = [] { return json_response(403, {{"message", "bad credentials"}}); };
  auto r = client().discover();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
  EXPECT_NE(r.error().message.find("check the email and password"), std::string::npos);
  for (int i = 0; i < 5; ++i)
    EXPECT_FALSE(client().discover());
  EXPECT_EQ(transport.count("/sessions"), 1u);
  env.now += config.retry.login_cooldown;
  EXPECT_FALSE(client().discover());
  EXPECT_EQ(transport.count("/sessions"), 2u);
}

TEST_F(NeatoClientTest, TransientFaultsAreRetriedWithJitteredBackoff) {
  config.auth = AuthMode::Token;  // no login, so the first "random" value goes to the backoff
  int calls = 0;
  cloud.robot = [&](const std::string&, const json&) {
    return ++calls < 3 ? HttpResponse{503, {{"content-type", "text/plain"}}, "busy"}
                       : json_response(200, state(1, 0));
  };
  ASSERT_TRUE(client().state(1));
  EXPECT_EQ(calls, 3);
  ASSERT_EQ(env.sleeps.size(), 2u);
  EXPECT_LE(env.sleeps[0], config.retry.initial_backoff);
  EXPECT_LE(env.sleeps[1], 2 * config.retry.initial_backoff);
  EXPECT_EQ(env.sleeps[0], Duration{int64_t(12345 % 501)});  // the injected "random" value
}

TEST_F(NeatoClientTest, GivesUpAfterMaxAttempts) {
  cloud.robot = [](const std::string&, const json&) { return json_response(502, {}); };
  auto r = client().state(1);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Transport);
  EXPECT_EQ(transport.count("/messages"), 3u);
}

TEST_F(NeatoClientTest, NotFoundIsOfflineAndRepeatedOnesRefetchTheList) {
  cloud.robot = [](const std::string&, const json&) {
    return json_response(404, {{"message", std::string(kCouldNotFindRobot)}});
  };
  ASSERT_TRUE(client().discover());
  for (int i = 0; i < 3; ++i) {
    auto r = client().state(1);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::Offline);
    EXPECT_NE(r.error().message.find("Could not find robot_serial"), std::string::npos);
  }
  EXPECT_EQ(client().list_fetches(), 1u);
  EXPECT_FALSE(client().state(1));  // the next request reads the list first
  EXPECT_EQ(client().list_fetches(), 2u);
  EXPECT_EQ(transport.count("/messages"), 4u);  // 404s are never retried
}

TEST_F(NeatoClientTest, CommandResultsMapToErrors) {
  std::string result;
  cloud.robot = [&](const std::string&, const json&) {
    json j = state(1, 0);
    j["result"] = result;
    return json_response(200, j);
  };
  const std::vector<std::pair<std::string, Errc>> cases = {{"not_on_charge_base", Errc::NotOnBase},
                                                           {"command_rejected", Errc::Rejected},
                                                           {"not_idle", Errc::Rejected},
                                                           {"command_not_found", Errc::Unsupported},
                                                           {"ko", Errc::Protocol},
                                                           {"bad_request", Errc::Protocol}};
  for (const auto& [res, code] : cases) {
    result = res;
    auto r = client().command(1, "sendToBase");
    ASSERT_FALSE(r) << res;
    EXPECT_EQ(r.error().code, code) << res << ": " << r.error().message;
  }
  result = "ok";
  EXPECT_TRUE(client().command(1, "pauseCleaning"));
}

TEST_F(NeatoClientTest, MalformedRepliesAreProtocolErrors) {
  std::string body;
  std::string type = "application/json";
  cloud.robot = [&](const std::string&, const json&) {
    return HttpResponse{200, {{"content-type", type}}, body};
  };
  for (const std::string& b : {std::string(R"({"state":1,"resu)"), std::string("[1,2]"),
                               std::string(R"({"state":1})"), std::string("")}) {
    body = b;
    auto r = client().state(1);
    ASSERT_FALSE(r) << b;
    EXPECT_EQ(r.error().code, Errc::Protocol) << b;
  }
  body = state(1, 0).dump();
  type = "text/html";
  auto r = client().state(1);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("content type 'text/html'"), std::string::npos);
}

TEST_F(NeatoClientTest, StartParamsFollowTheHouseCleaningVersion) {
  const std::vector<std::pair<std::string, json>> cases = {
      {"basic-1", {{"category", 2}, {"mode", 2}, {"modifier", 1}}},
      {"minimal-2", {{"category", 2}, {"navigationMode", 1}}},
      {"basic-2", {{"category", 2}, {"mode", 2}, {"modifier", 1}, {"navigationMode", 1}}},
      {"basic-3", {{"category", 2}, {"mode", 2}, {"navigationMode", 1}}},
      {"basic-4", {{"category", 2}, {"mode", 2}, {"navigationMode", 1}}}};
  for (const auto& [version, params] : cases) {
    json sent;
    cloud.robot = [&](const std::string& cmd, const json& body) {
      if (cmd == "startCleaning") sent = body["params"];
      return json_response(200, state(cmd == "startCleaning" ? 2 : 1, 1, version));
    };
    client_.reset();
    ASSERT_TRUE(client().state(1));
    ASSERT_TRUE(client().command(1, "startCleaning")) << version;
    EXPECT_EQ(sent, params) << version;
  }
}

TEST_F(NeatoClientTest, ZoneCleanThroughAConfiguredBoundary) {
  config.zones = {{7, kSerial, "2019-04-15T15:21:37Z", "b-7"}};
  json sent;
  cloud.robot = [&](const std::string& cmd, const json& body) {
    if (cmd == "startCleaning") sent = body["params"];
    json j = state(2, 11);
    j["cleaning"] = {{"category", 4}, {"boundary", {{"id", "b-7"}, {"name", "Line 7"}}}};
    return json_response(200, j);
  };
  Zone zone{7, "Line 7", {}, {0, 0, 2, 2}};
  auto s = client().clean_zone(1, zone);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(sent, json({{"category", 4},
                        {"mode", 2},
                        {"navigationMode", 1},
                        {"mapId", "2019-04-15T15:21:37Z"},
                        {"boundaryId", "b-7"}}));
  EXPECT_EQ(s->status.zone, 7);
  // A zone without a binding, and no permission to create one: a clear error.
  auto none = client().clean_zone(1, Zone{8, "Line 8", {}, {0, 0, 1, 1}});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, Errc::Unsupported);
}

TEST_F(NeatoClientTest, ZoneParamsPerVersion) {
  ZoneBinding b{1, kSerial, "m", "b"};
  auto adv = zone_clean_params({{"houseCleaning", "advanced-4"}}, b, 1, 2);
  ASSERT_TRUE(adv);
  EXPECT_EQ((*adv)["boundaryIds"], json::array({"b"}));
  EXPECT_FALSE(adv->contains("boundaryId"));
  auto old = zone_clean_params({{"houseCleaning", "basic-3"}}, b, 1, 2);
  ASSERT_FALSE(old);
  EXPECT_EQ(old.error().code, Errc::Unsupported);
}

TEST_F(NeatoClientTest, SecretsNeverReachTheLog) {
  cloud.login = [] { return json_response(403, {}); };
  (void)client().discover();
  env.now += config.retry.login_cooldown;
  cloud.login = FakeCloud{}.login;
  ASSERT_TRUE(client().discover());
  cloud.robot = [](const std::string&, const json&) { return json_response(404, {}); };
  for (int i = 0; i < 4; ++i)
    (void)client().state(1);
  const std::string text = log.text();
  EXPECT_NE(text.find("logged in"), std::string::npos) << text;  // the log did capture
  for (const char* secret : {kPassword, kSecret, kSession})
    EXPECT_EQ(text.find(secret), std::string::npos) << secret;
}

}  // namespace
}  // namespace roboclean::neato
