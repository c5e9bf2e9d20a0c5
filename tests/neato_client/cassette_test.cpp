// Recorded-HTTP tests: the real client, libcurl and TLS against cassettes replayed over HTTPS.
#include <curl/curl.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "neato_client/curl_transport.hpp"
#include "neato_client/neato_client.hpp"
#include "tests/neato_client/replay_server.hpp"
#include "tests/neato_client/test_support.hpp"

namespace roboclean::neato {
namespace {

using nlohmann::json;
using testing::ReplayServer;

constexpr const char* kSerial = "OPS01234-0123456789AB";

std::string random_hex(size_t n, bool upper) {
  static std::mt19937_64 rng{std::random_device{}()};
  const char* digits = upper ? "0123456789ABCDEF" : "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i)
    s.push_back(digits[rng() % 16]);
  return s;
}

class CurlEnvironment : public ::testing::Environment {
  void SetUp() override { curl_global_init(CURL_GLOBAL_DEFAULT); }
  void TearDown() override { curl_global_cleanup(); }
};
const auto* const kCurl = ::testing::AddGlobalTestEnvironment(new CurlEnvironment);

// One CA and certificate for the whole binary: key generation is the slow part.
const sim::TlsMaterial& tls() {
  static const sim::TlsMaterial material = *sim::make_tls_material({"127.0.0.1", "localhost"});
  return material;
}
const std::string& ca_file() {
  static const std::string path = [] {
    auto dir = std::filesystem::temp_directory_path() / ("roboclean-ca-" + random_hex(8, false));
    std::filesystem::create_directories(dir);
    (void)sim::write_tls_files(dir.string(), tls());
    return (dir / "ca.pem").string();
  }();
  return path;
}

class CassetteTest : public ::testing::Test {
 protected:
  CassetteTest() {
    subs = {{"${SECRET_KEY}", random_hex(32, true)},
            {"${ACCESS_TOKEN}", random_hex(64, false)},
            {"${PASSWORD}", "pw-" + random_hex(12, false)},
            {"${EMAIL}", "ops-" + random_hex(6, false) + "@example.com"},
            {"${URL}", "https://maps.invalid/floor.png"}};
    config.auth = AuthMode::Token;
    config.token = subs["${ACCESS_TOKEN}"];
    config.email = subs["${EMAIL}"];
    config.password = subs["${PASSWORD}"];
    config.ca_file = ca_file();
    config.retry = {3, Duration{1}, Duration{5}, 3, Duration{60'000}, Duration{3'600'000}};
    // TLS handshakes are slow under the sanitizers: the client's limits follow the test scale.
    using roboclean::testing::scaled;
    config.timeouts = {scaled(Duration{2000}), scaled(Duration{1000}), 1, scaled(Duration{1000})};
    config.zones = {{2, kSerial, "2019-04-15T15:21:37Z", "6f1c2a9e-2b1d-4c57-9f1e-3a8d2e7b0c11"}};
  }
  ~CassetteTest() override {
    if (server) {
      for (const auto& e : server->errors())
        ADD_FAILURE() << e;
      EXPECT_EQ(server->remaining(), 0u) << "cassette not played to the end";
      const std::string text = log.text();
      for (const char* key : {"${SECRET_KEY}", "${ACCESS_TOKEN}", "${PASSWORD}"})
        EXPECT_EQ(text.find(subs[key]), std::string::npos) << key << " leaked into the log";
    }
  }
  NeatoClient& play(const std::string& cassette) {
    server = std::make_unique<ReplayServer>(testing::load_cassette(cassette), subs, tls());
    EXPECT_TRUE(server->start()) << cassette;
    config.beehive_url = server->base_url() + "/";
    transport = std::make_unique<CurlTransport>(curl_options(config));
    client = std::make_unique<NeatoClient>(config, *transport, Environment::system());
    return *client;
  }

  testing::Substitutions subs;
  NeatoBackendConfig config;
  testing::LogCapture log;
  std::unique_ptr<ReplayServer> server;
  std::unique_ptr<CurlTransport> transport;
  std::unique_ptr<NeatoClient> client;
};

const Zone kZone{2, "Line 2", {}, {2, 2, 6, 6}};

TEST_F(CassetteTest, LoginRobotListAndMaps) {
  config.auth = AuthMode::Password;
  auto& c = play("login_robot_list.json");
  auto robots = c.discover();
  ASSERT_TRUE(robots) << robots.error().message;
  ASSERT_EQ(robots->size(), 1u);  // the unlinked one is ignored
  EXPECT_EQ((*robots)[0].name, "Robbie");
  EXPECT_EQ((*robots)[0].model, "BotVacD7Connected");
  auto maps = c.persistent_maps(1);
  ASSERT_TRUE(maps) << maps.error().message;
  ASSERT_EQ(maps->size(), 1u);
  EXPECT_EQ((*maps)[0].id, "2019-04-15T15:21:37Z");
}

TEST_F(CassetteTest, PollingThroughACleanCycle) {
  auto& c = play("poll_clean_cycle.json");
  auto s = c.state(1);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_TRUE(s->status.docked);
  auto started = c.clean_zone(1, kZone);
  ASSERT_TRUE(started) << started.error().message;
  std::vector<std::pair<RobotState, RobotAction>> seen;
  for (int i = 0; i < 3; ++i) {
    auto p = c.state(1);
    ASSERT_TRUE(p) << p.error().message;
    seen.emplace_back(p->status.state, p->status.action);
    if (p->status.state == RobotState::Busy) {
      EXPECT_EQ(p->status.zone, 2);
    }
    if (i == 2) {
      EXPECT_EQ(p->status.alert, "clean_completed_to_start");
      EXPECT_TRUE(p->status.charging);
    }
  }
  EXPECT_EQ(seen, (std::vector<std::pair<RobotState, RobotAction>>{
                      {RobotState::Busy, RobotAction::MapCleaning},
                      {RobotState::Busy, RobotAction::Docking},
                      {RobotState::Idle, RobotAction::None}}));
  // Four polls and a command over one connection: no new TLS handshake per poll.
  EXPECT_EQ(transport->stats().requests, 6u);
  EXPECT_LE(server->handshakes(), 2u);  // Beehive's channel and the robot's
}

TEST_F(CassetteTest, ZoneCleanCreatesTheBoundary) {
  config.zones.clear();
  config.create_boundaries = true;
  auto map = parse_factory_map(
      "10 8 1 0\nB" + std::string(9, 'E') + "\n" +
          [] {
            std::string rows;
            for (int i = 0; i < 7; ++i)
              rows += std::string(10, 'E') + "\n";
            return rows;
          }(),
      "t.map");
  ASSERT_TRUE(map) << map.error().message;
  config.factory_map = std::make_shared<FactoryMap>(*map);
  auto& c = play("zone_clean_create_boundary.json");
  auto s = c.clean_zone(1, kZone);
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->status.action, RobotAction::MapCleaning);
  EXPECT_EQ(c.zone_of(1, "6f1c2a9e-2b1d-4c57-9f1e-3a8d2e7b0c11"), 2);
}

TEST_F(CassetteTest, OfflineRobotAndListRefetch) {
  auto& c = play("error_offline_refetch.json");
  for (int i = 0; i < 3; ++i) {
    auto s = c.state(1);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, Errc::Offline);
  }
  auto back = c.state(1);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(c.list_fetches(), 2u);
}

TEST_F(CassetteTest, CommandResults) {
  auto& c = play("error_command_results.json");
  ASSERT_TRUE(c.state(1));
  EXPECT_EQ(c.clean_zone(1, kZone).error().code, Errc::NotOnBase);
  EXPECT_EQ(c.clean_zone(1, kZone).error().code, Errc::Rejected);
  EXPECT_EQ(c.command(1, "sendToBase").error().code, Errc::Unsupported);
  EXPECT_EQ(c.get_map_boundaries(1, "nope").error().code, Errc::NotFound);
}

TEST_F(CassetteTest, ReLoginAfter401) {
  config.auth = AuthMode::Password;
  auto& c = play("error_relogin.json");
  auto r = c.discover();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(c.login_count(), 2u);
}

TEST_F(CassetteTest, BadPassword) {
  config.auth = AuthMode::Password;
  auto& c = play("error_bad_password.json");
  auto r = c.discover();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
  EXPECT_FALSE(c.discover());  // within the cooldown: no request (the cassette has only one)
}

TEST_F(CassetteTest, TransientFaultsRetried) {
  auto& c = play("error_transient_retry.json");
  ASSERT_TRUE(c.discover());
  auto s = c.state(1);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Errc::Transport);
  EXPECT_NE(s.error().message.find("HTTP 500"), std::string::npos);
}

TEST_F(CassetteTest, MalformedAndTruncatedBodies) {
  auto& c = play("malformed_bodies.json");
  const std::vector<std::string> expected = {"not valid JSON", "content type 'text/html'",
                                             "'details.charge': expected integer",
                                             "not valid JSON"};
  for (const auto& e : expected) {
    auto s = c.state(1);
    ASSERT_FALSE(s) << e;
    EXPECT_EQ(s.error().code, Errc::Protocol);
    EXPECT_NE(s.error().message.find(e), std::string::npos) << s.error().message;
  }
  auto retried = c.state(1);  // the dropped transfer is retried and the next reply is good
  EXPECT_TRUE(retried) << retried.error().message;
  auto stateless = c.state(1);
  ASSERT_FALSE(stateless);
  EXPECT_NE(stateless.error().message.find("no robot state"), std::string::npos);
}

TEST_F(CassetteTest, SlowAndHangingServer) {
  config.retry.max_attempts = 1;
  config.timeouts.total = roboclean::testing::scaled(Duration{600});  // the hang is 5 s
  auto& c = play("slow_and_hanging.json");
  EXPECT_TRUE(c.state(1));  // 150 ms is slow but fine
  const auto t0 = std::chrono::steady_clock::now();
  auto hung = c.state(1);
  const auto waited = std::chrono::steady_clock::now() - t0;
  ASSERT_FALSE(hung);
  EXPECT_EQ(hung.error().code, Errc::Timeout);
  EXPECT_LT(waited, roboclean::testing::scaled(std::chrono::seconds(2)));
  EXPECT_TRUE(c.state(1));  // a new connection; the client recovers
}

TEST_F(CassetteTest, TheReplayCatchesABadSignatureAndAnUnexpectedRequest) {
  json cassette = testing::load_cassette("slow_and_hanging.json");
  cassette["robots"][kSerial] = "${OTHER_KEY}";  // the server checks against another secret
  subs["${OTHER_KEY}"] = random_hex(32, true);
  server = std::make_unique<ReplayServer>(cassette, subs, tls());
  ASSERT_TRUE(server->start());
  config.beehive_url = server->base_url() + "/";
  transport = std::make_unique<CurlTransport>(curl_options(config));
  client = std::make_unique<NeatoClient>(config, *transport, Environment::system());
  EXPECT_FALSE(client->state(1));
  auto errors = server->take_errors();
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "interaction 1: bad Nucleo signature");
  EXPECT_FALSE(client->persistent_maps(1));  // not in the cassette at this point
  errors = server->take_errors();
  ASSERT_GE(errors.size(), 2u);  // method, path and headers all differ
  EXPECT_NE(errors[0].find("method GET, expected POST"), std::string::npos);
  // Close the client's keep-alive connection first: the server waits for open ones on stop.
  client.reset();
  transport.reset();
  server.reset();
}

TEST_F(CassetteTest, WrongCaOrPinFailsTls) {
  auto& c = play("login_robot_list.json");
  (void)c;
  // A transport trusting the system store only must refuse the test CA's certificate.
  CurlOptions system_only = curl_options(config);
  system_only.ca_file.clear();
  CurlTransport strict(system_only);
  auto r = strict.perform({"GET", server->base_url() + "/sessions", {}, "", "x"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Transport);
  CurlOptions pinned = curl_options(config);
  pinned.pinned_public_key = "sha256//AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAA=";
  CurlTransport wrong_pin(pinned);
  EXPECT_FALSE(wrong_pin.perform({"GET", server->base_url() + "/sessions", {}, "", "x"}));
  // The right pin passes TLS; the replay then plays the cassette normally.
  config.auth = AuthMode::Password;
  config.pinned_public_key = *sim::public_key_pin(tls().cert_pem);
  transport = std::make_unique<CurlTransport>(curl_options(config));
  client = std::make_unique<NeatoClient>(config, *transport, Environment::system());
  ASSERT_TRUE(client->discover());
  ASSERT_TRUE(client->persistent_maps(1));
}

}  // namespace
}  // namespace roboclean::neato
