// The Neato client under faults, over a scripted transport: which commands are sent again,
// how an unclear one is settled from the robot's state, Retry-After, and replies of wrong types.
#include <curl/curl.h>
#include <gtest/gtest.h>

#include "base/caught.hpp"
#include "neato_client/curl_transport.hpp"
#include "neato_client/neato_backend.hpp"
#include "neato_client/neato_client.hpp"
#include "neato_client/signing.hpp"
#include "neato_client/work_pool.hpp"
#include "tests/neato_client/test_support.hpp"

namespace roboclean::neato {
namespace {

using nlohmann::json;
using testing::FakeEnv;
using testing::FakeTransport;
using testing::json_response;

constexpr const char* kFaultsSerial = "OPS01234-0123456789AB";
constexpr const char* kFaultsSecret = "5EC2E7K3Y0123456789ABCDEF0123456";

json state_reply(int st, int action) {
  return {{"version", 1},
          {"reqId", "1"},
          {"result", "ok"},
          {"data", json::object()},
          {"state", st},
          {"action", action},
          {"details", {{"isDocked", st == 1}, {"isCharging", false}, {"charge", 90}}},
          {"availableServices", {{"houseCleaning", "basic-4"}, {"maps", "basic-2"}}}};
}

json robot_list(json name = "Robbie") {
  return json::array({{{"serial", kFaultsSerial},
                       {"name", name},
                       {"secret_key", kFaultsSecret},
                       {"linked_at", "2024-01-01T00:00:00Z"},
                       {"nucleo_url", "https://nucleo.test:4443"}}});
}

// Scripted Nucleo: `answer` per command; counts what arrived.
class FaultsTest : public ::testing::Test {
 protected:
  FaultsTest() {
    config.auth = AuthMode::Token;
    config.token = "tok";
    config.retry.max_attempts = 3;
    transport.set_handler([this](const HttpRequest& r) -> Result<HttpResponse> {
      if (r.url.ends_with("/users/me/robots")) return json_response(200, list);
      json body = json::parse(r.body);
      const std::string cmd = body["cmd"];
      ++sent[cmd];
      return answer(cmd);
    });
  }
  NeatoClient& client() {
    if (!client_) client_ = std::make_unique<NeatoClient>(config, transport, env.env());
    return *client_;
  }

  NeatoBackendConfig config;
  json list = robot_list();
  std::function<Result<HttpResponse>(const std::string&)> answer = [](const std::string&) {
    return json_response(200, state_reply(1, 0));
  };
  std::map<std::string, int> sent;
  FakeTransport transport;
  FakeEnv env;
  testing::LogCapture log;
  std::unique_ptr<NeatoClient> client_;
};

TEST_F(FaultsTest, CommandThatNeverLeftIsSentAgain) {
  int fails = 2;
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "sendToBase" && fails-- > 0)
      return fail(Errc::Transport,
                  std::string("connect refused ") + std::string(testing::kNotSent));
    return json_response(200, state_reply(2, 4));
  };
  auto r = client().command(1, "sendToBase");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(sent["sendToBase"], 3);
  EXPECT_EQ(client().command_stats().ambiguous, 0u);
}

TEST_F(FaultsTest, CommandWithoutReplyIsNeverResentButSettledFromTheState) {
  // The reply to startCleaning got lost (timeout after sending); the robot is cleaning.
  bool started = false;
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "startCleaning") {
      started = true;
      return fail(Errc::Timeout, "POST /vendors/neato/robots/x/messages: timed out");
    }
    return json_response(200, started ? state_reply(2, 1) : state_reply(1, 0));
  };
  auto r = client().command(1, "startCleaning");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(sent["startCleaning"], 1);
  EXPECT_EQ(r->status.state, RobotState::Busy);
  auto st = client().command_stats();
  EXPECT_EQ(st.ambiguous, 1u);
  EXPECT_EQ(st.reconciled_applied, 1u);
}

TEST_F(FaultsTest, CommandThatDidNotRunFailsSoTheAgentCanTryLater) {
  for (int status : {500, 502, 503, 504}) {
    sent.clear();
    answer = [&](const std::string& cmd) -> Result<HttpResponse> {
      if (cmd == "startCleaning") return json_response(status, {{"message", "down"}});
      return json_response(200, state_reply(1, 0));  // still idle
    };
    auto r = client().command(1, "startCleaning");
    ASSERT_FALSE(r) << status;
    EXPECT_EQ(r.error().code, Errc::Transport) << status;
    EXPECT_NE(r.error().message.find("was not carried out"), std::string::npos)
        << r.error().message;
    EXPECT_EQ(sent["startCleaning"], 1) << "HTTP " << status << " must not be retried";
  }
  // A timeout stays a timeout.
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "pauseCleaning") return fail(Errc::Timeout, "timed out");
    return json_response(200, state_reply(2, 1));
  };
  env.sleeps.clear();
  sent.clear();
  auto r = client().command(1, "pauseCleaning");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Timeout);
  EXPECT_EQ(client().command_stats().reconciled_not_applied, 5u);
  // ... and is called failed only after a second look, the settle time later; a 5xx is final.
  EXPECT_EQ(env.sleeps, std::vector<Duration>{config.timeouts.settle});
  EXPECT_EQ(sent["getRobotState"], 2);
}

TEST_F(FaultsTest, ACommandTheCloudCarriesOutAfterTheTimeoutIsASuccess) {
  // The read overtakes the timed-out request: the robot starts only after the client gave up.
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "startCleaning") return fail(Errc::Timeout, "timed out");
    const bool started = !env.sleeps.empty();
    return json_response(200, started ? state_reply(2, 1) : state_reply(1, 0));
  };
  ASSERT_TRUE(client().state(1));  // services known: no extra read
  auto r = client().command(1, "startCleaning");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(sent["startCleaning"], 1);
  EXPECT_EQ(env.sleeps, std::vector<Duration>{config.timeouts.settle});
  EXPECT_EQ(client().command_stats().reconciled_applied, 1u);
  EXPECT_EQ(client().command_stats().reconciled_not_applied, 0u);
}

TEST_F(FaultsTest, AShortRunThatStartedAndEndedWhileTheClientWaitedIsASuccess) {
  // The start arrives late, and the whole run is over by the second look: its alert tells.
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "startCleaning") return fail(Errc::Timeout, "timed out");
    json idle = state_reply(1, 0);
    if (!env.sleeps.empty()) idle["alert"] = "clean_completed_to_start";
    return json_response(200, idle);
  };
  ASSERT_TRUE(client().state(1));  // services known: no extra read
  auto r = client().command(1, "startCleaning");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(sent["startCleaning"], 1);
  // An alert that was there before proves nothing.
  env.sleeps.clear();
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "startCleaning") return fail(Errc::Timeout, "timed out");
    json idle = state_reply(1, 0);
    idle["alert"] = "clean_completed_to_start";
    return json_response(200, idle);
  };
  auto stale = client().command(1, "startCleaning");
  ASSERT_FALSE(stale);
  EXPECT_NE(stale.error().message.find("not carried out"), std::string::npos);
}

TEST_F(FaultsTest, AcceptedCommandWithAnUnreadableStateIsASuccess) {
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "stopCleaning") {
      json j = state_reply(1, 0);
      j["details"] = "broken";
      return json_response(200, j);
    }
    return json_response(200, state_reply(1, 0));
  };
  EXPECT_TRUE(client().command(1, "stopCleaning"));
  EXPECT_EQ(sent["stopCleaning"], 1);
  EXPECT_EQ(sent["getRobotState"], 1);
}

TEST_F(FaultsTest, UnreadableReplyToACommandIsSettledFromTheState) {
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "resumeCleaning")
      return HttpResponse{200, {{"content-type", "application/json"}}, R"({"version":1,"res)"};
    return json_response(200, state_reply(2, 11));
  };
  EXPECT_TRUE(client().command(1, "resumeCleaning"));
  EXPECT_EQ(sent["resumeCleaning"], 1);
}

TEST_F(FaultsTest, UnknownFateWhenTheStateCannotBeReadEither) {
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "sendToBase") return fail(Errc::Transport, "recv failure");
    return json_response(502, {});
  };
  auto r = client().command(1, "sendToBase");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Transport);
  EXPECT_NE(r.error().message.find("could not be read"), std::string::npos) << r.error().message;
  EXPECT_EQ(sent["sendToBase"], 1);
  EXPECT_EQ(client().command_stats().unresolved, 1u);
}

TEST_F(FaultsTest, TooManyRequestsIsSentAgainAfterRetryAfter) {
  int limited = 1;
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "startCleaning" && limited-- > 0) {
      auto r = json_response(429, {{"message", "slow down"}});
      r.headers.emplace_back("retry-after", "2");
      return r;
    }
    return json_response(200, state_reply(2, 1));
  };
  ASSERT_TRUE(client().state(1));  // services known: no extra read
  env.sleeps.clear();
  ASSERT_TRUE(client().command(1, "startCleaning"));
  EXPECT_EQ(sent["startCleaning"], 2);  // 429: the cloud did not pass it on
  ASSERT_EQ(env.sleeps.size(), 1u);
  EXPECT_EQ(env.sleeps[0], Duration{2000});
}

TEST_F(FaultsTest, LongRetryAfterHoldsTheRobotWithoutSleepingOrSending) {
  answer = [&](const std::string&) -> Result<HttpResponse> {
    auto r = json_response(503, {{"message", "maintenance"}});
    r.headers.emplace_back("retry-after", "99999999999999999999999999");  // clamped to 1 h
    return r;
  };
  auto first = client().state(1);
  ASSERT_FALSE(first);
  EXPECT_EQ(sent["getRobotState"], 1);  // no retry into a long pause
  EXPECT_TRUE(env.sleeps.empty());
  auto held = client().state(1);
  ASSERT_FALSE(held);
  EXPECT_NE(held.error().message.find("Retry-After"), std::string::npos) << held.error().message;
  EXPECT_EQ(sent["getRobotState"], 1);  // nothing sent while held
  {
    std::lock_guard g(env.mutex);
    env.now += std::chrono::minutes(59);
  }
  EXPECT_FALSE(client().state(1));
  EXPECT_EQ(sent["getRobotState"], 1);  // still within the clamped hour
  {
    std::lock_guard g(env.mutex);
    env.now += std::chrono::minutes(2);
  }
  answer = [](const std::string&) -> Result<HttpResponse> {
    return json_response(200, state_reply(1, 0));
  };
  EXPECT_TRUE(client().state(1));
}

TEST(RetryAfter, BothFormsClampedAndNeverOverflowing) {
  const TimePoint now{std::chrono::sys_days{std::chrono::year{2026} / 4 / 8}};
  const Duration hour{3'600'000};
  EXPECT_EQ(parse_retry_after("120", now, hour), Duration{120'000});
  EXPECT_EQ(parse_retry_after(" 5 ", now, hour), Duration{5'000});
  EXPECT_EQ(parse_retry_after("0", now, hour), Duration{0});
  EXPECT_EQ(parse_retry_after("3600", now, hour), hour);
  EXPECT_EQ(parse_retry_after("9223372036854775807", now, hour), hour);
  EXPECT_EQ(parse_retry_after("18446744073709551616", now, hour), hour);
  EXPECT_EQ(parse_retry_after(std::string(400, '9'), now, hour), hour);
  for (const char* bad : {"", "-1", "1.5", "abc", "5s", "+3", "Wed, 08 Apr 2026 12:00:00"})
    EXPECT_FALSE(parse_retry_after(bad, now, hour)) << bad;
  EXPECT_EQ(parse_retry_after(http_date(now + std::chrono::seconds(30)), now, hour),
            Duration{30'000});
  EXPECT_EQ(parse_retry_after(http_date(now - std::chrono::hours(5)), now, hour), Duration{0});
  EXPECT_EQ(parse_retry_after("Fri, 31 Dec 9999 23:59:59 GMT", now, hour), hour);
  EXPECT_EQ(parse_retry_after("Mon, 01 Jan 0001 00:00:00 GMT", now, hour), Duration{0});
}

TEST(CurlDelivery, OnlyFailuresBeforeTheRequestCountAsNotSent) {
  for (CURLcode c :
       {CURLE_COULDNT_RESOLVE_HOST, CURLE_COULDNT_RESOLVE_PROXY, CURLE_COULDNT_CONNECT,
        CURLE_SSL_CONNECT_ERROR, CURLE_PEER_FAILED_VERIFICATION, CURLE_SSL_PINNEDPUBKEYNOTMATCH})
    EXPECT_TRUE(never_sent(c, 0)) << curl_easy_strerror(c);
  EXPECT_TRUE(never_sent(CURLE_OPERATION_TIMEDOUT, 0));  // connect timeout
  EXPECT_FALSE(never_sent(CURLE_OPERATION_TIMEDOUT, 310));
  for (CURLcode c : {CURLE_RECV_ERROR, CURLE_GOT_NOTHING, CURLE_SEND_ERROR, CURLE_PARTIAL_FILE,
                     CURLE_WRITE_ERROR, CURLE_HTTP2, CURLE_FILESIZE_EXCEEDED})
    EXPECT_FALSE(never_sent(c, 300)) << curl_easy_strerror(c);
}

TEST(CommandVerdict, WhatTheStateSaysAboutEachCommand) {
  auto with = [](RobotState st, RobotAction a, bool docked = false, std::string boundary = "") {
    NeatoState s;
    s.status.state = st;
    s.status.action = a;
    s.status.docked = docked;
    s.boundary_id = std::move(boundary);
    return s;
  };
  using S = RobotState;
  using A = RobotAction;
  EXPECT_EQ(command_verdict("startCleaning", with(S::Busy, A::HouseCleaning)), Verdict::Applied);
  EXPECT_EQ(command_verdict("startCleaning", with(S::Busy, A::MapCleaning, false, "b1"), "b1"),
            Verdict::Applied);
  EXPECT_EQ(command_verdict("startCleaning", with(S::Busy, A::MapCleaning, false, "b2"), "b1"),
            Verdict::NotApplied);
  EXPECT_EQ(command_verdict("startCleaning", with(S::Idle, A::None, true)), Verdict::NotApplied);
  EXPECT_EQ(command_verdict("startCleaning", with(S::Busy, A::Docking)), Verdict::NotApplied);
  EXPECT_EQ(command_verdict("startCleaning", with(S::Paused, A::HouseCleaning)), Verdict::Unknown);
  EXPECT_EQ(command_verdict("stopCleaning", with(S::Idle, A::None)), Verdict::Applied);
  EXPECT_EQ(command_verdict("stopCleaning", with(S::Busy, A::HouseCleaning)), Verdict::NotApplied);
  EXPECT_EQ(command_verdict("pauseCleaning", with(S::Paused, A::None)), Verdict::Applied);
  EXPECT_EQ(command_verdict("pauseCleaning", with(S::Busy, A::MapCleaning)), Verdict::NotApplied);
  EXPECT_EQ(command_verdict("resumeCleaning", with(S::Busy, A::MapCleaning)), Verdict::Applied);
  EXPECT_EQ(command_verdict("resumeCleaning", with(S::Paused, A::None)), Verdict::NotApplied);
  EXPECT_EQ(command_verdict("sendToBase", with(S::Busy, A::Docking)), Verdict::Applied);
  EXPECT_EQ(command_verdict("sendToBase", with(S::Idle, A::None, true)), Verdict::Applied);
  EXPECT_EQ(command_verdict("sendToBase", with(S::Busy, A::MapCleaning)), Verdict::NotApplied);
}

TEST_F(FaultsTest, NullNameInTheRobotListKeepsTheRobot) {
  list = robot_list(nullptr);
  auto robots = client().discover();
  ASSERT_TRUE(robots) << robots.error().message;
  ASSERT_EQ(robots->size(), 1u);
  EXPECT_EQ(robots->front().name, kFaultsSerial);
  // Every other field of a wrong type: the robot is skipped, nothing throws.
  for (const char* key : {"serial", "secret_key", "nucleo_url", "name"}) {
    list = robot_list();
    list[0][key] = json::array({1, 2});
    client_.reset();
    auto r = client().discover();
    ASSERT_TRUE(r) << key;
    EXPECT_TRUE(r->empty()) << key;
  }
}

TEST_F(FaultsTest, WrongTypesInAStateReplyAreLocatedErrors) {
  answer = [&](const std::string&) -> Result<HttpResponse> {
    json j = state_reply(1, 0);
    j["details"]["charge"] = "full";
    return json_response(200, j);
  };
  auto r = client().state(1);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Protocol);
  EXPECT_NE(r.error().message.find(kFaultsSerial), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("details.charge"), std::string::npos) << r.error().message;
}

TEST_F(FaultsTest, BoundariesOfWrongTypesDoNotThrow) {
  config.create_boundaries = true;
  auto map = parse_factory_map("4 4 1 0\nBEEE\nEEEE\nEEEE\nEEEE\n", "t.map");
  ASSERT_TRUE(map);
  config.factory_map = std::make_shared<FactoryMap>(*map);
  answer = [&](const std::string& cmd) -> Result<HttpResponse> {
    if (cmd == "getMapBoundaries" || cmd == "setMapBoundaries") {
      json j = {{"version", 1}, {"reqId", "1"}, {"result", "ok"}};
      j["data"]["boundaries"] =
          json::array({{{"name", 7}, {"type", nullptr}, {"id", 3}}, {{"name", nullptr}}, 5, "x"});
      return json_response(200, j);
    }
    return json_response(200, state_reply(1, 0));
  };
  transport.set_handler(
      [&, inner = transport.requests()](const HttpRequest& r) -> Result<HttpResponse> {
        if (r.url.ends_with("/users/me/robots")) return json_response(200, list);
        if (r.url.ends_with("/persistent_maps"))
          return json_response(200, json::array({{{"id", 17}, {"name", nullptr}}}));
        json body = json::parse(r.body);
        return answer(body["cmd"]);
      });
  auto r = client().clean_zone(1, Zone{3, "Z", {}, {1, 1, 3, 3}});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Protocol);
  EXPECT_NE(r.error().message.find("did not appear"), std::string::npos) << r.error().message;
}

// The backend's barrier: a job that throws still completes its callback.
class ThrowingTransport final : public HttpTransport {
 public:
  Result<HttpResponse> perform(const HttpRequest&) override {
    throw std::runtime_error("boom from a parser");
  }
};

TEST(WorkPoolBarrier, AThrowingRequestStillCompletesItsCallback) {
  testing::PumpExecutor loop;
  ThrowingTransport transport;
  NeatoBackendConfig config;
  config.auth = AuthMode::Token;
  config.token = "tok";
  FakeEnv env;
  NeatoBackend backend(loop, config, transport, env.env());
  int calls = 0;
  std::optional<Result<RobotStatus>> got;
  backend.query_status(1, [&](Result<RobotStatus> r) {
    ++calls;
    got = std::move(r);
  });
  ASSERT_TRUE(loop.pump_until([&] { return got.has_value(); }));
  ASSERT_FALSE(*got);
  EXPECT_EQ(got->error().code, Errc::Protocol);
  EXPECT_NE(got->error().message.find("boom"), std::string::npos);
  // And the worker is still there for the next one.
  std::optional<Result<void>> next;
  backend.send_to_base(1, [&](Result<void> r) { next = std::move(r); });
  ASSERT_TRUE(loop.pump_until([&] { return next.has_value(); }));
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(backend.queued(), 0u);
}

// The barrier every backend's blocking calls share (Neato, Valetudo, neato_serial).
TEST(WorkPoolBarrier, AnyThrowIsAnErrorNamingTheRobotCountedForItsComponent) {
  testing::PumpExecutor loop;
  WorkPool pool(1);
  auto alive = std::make_shared<std::atomic<bool>>(true);
  const uint64_t before = caught_counts()["neato_serial"];
  std::vector<Result<int>> got;
  auto keep = [&](Result<int> r) { got.push_back(std::move(r)); };
  pool.call<Result<int>>(
      "robot:1", loop, alive, "neato_serial", "robot 1 (/dev/ttyACM0)",
      []() -> Result<int> { throw std::runtime_error("bad reply"); }, keep);
  pool.call<Result<int>>(
      "robot:1", loop, alive, "neato_serial", "robot 1 (/dev/ttyACM0)",
      []() -> Result<int> { throw 42; }, keep);
  pool.call<Result<int>>(
      "robot:1", loop, alive, "neato_serial", "robot 1 (/dev/ttyACM0)",
      []() -> Result<int> { return 7; }, keep);
  ASSERT_TRUE(loop.pump_until([&] { return got.size() == 3; }));
  ASSERT_FALSE(got[0]);
  EXPECT_EQ(got[0].error().code, Errc::Protocol);
  EXPECT_EQ(got[0].error().message, "robot 1 (/dev/ttyACM0): internal error: bad reply");
  ASSERT_FALSE(got[1]);
  EXPECT_EQ(got[1].error().message, "robot 1 (/dev/ttyACM0): internal error");
  ASSERT_TRUE(got[2]);
  EXPECT_EQ(*got[2], 7);
  EXPECT_EQ(caught_counts()["neato_serial"], before + 2);
  // A backend gone (alive false) gets no answer.
  alive->store(false);
  bool answered = false;
  pool.call<Result<int>>(
      "robot:1", loop, alive, "neato_serial", "robot 1", [] { return Result<int>(1); },
      [&](Result<int>) { answered = true; });
  EXPECT_FALSE(loop.pump_until([&] { return answered; }, std::chrono::milliseconds(300)));
}

}  // namespace
}  // namespace roboclean::neato
