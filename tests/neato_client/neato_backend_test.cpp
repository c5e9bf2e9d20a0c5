#include "neato_client/neato_backend.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include "base/real_executor.hpp"
#include "tests/neato_client/test_support.hpp"
#include "tests/support/eventually.hpp"

namespace roboclean::neato {
namespace {

using nlohmann::json;
using testing::FakeEnv;
using testing::FakeTransport;
using testing::json_response;
using testing::PumpExecutor;

json robot_entry(const std::string& serial) {
  return {{"serial", serial},
          {"name", "R " + serial},
          {"model", "BotVacD7Connected"},
          {"secret_key", "K" + serial},
          {"linked_at", "2024-01-01T00:00:00Z"},
          {"nucleo_url", "https://nucleo.test"}};
}

class NeatoBackendTest : public ::testing::Test {
 protected:
  NeatoBackendTest() {
    config.auth = AuthMode::Token;
    config.token = "t";
    config.robots = {"SLOW", "FAST"};
    config.worker_threads = 2;
    transport.set_handler([this](const HttpRequest& r) -> Result<HttpResponse> {
      if (r.url.ends_with("/users/me/robots"))
        return json_response(
            200, json::array({robot_entry("FAST"), robot_entry("SLOW"), robot_entry("OTHER")}));
      // Bounded, so that a test that never releases SLOW cannot hang the worker for good.
      if (r.url.find("/SLOW/") != std::string::npos) {
        std::shared_future<void> f = released;  // a copy per thread, as shared_future wants
        f.wait_for(roboclean::testing::scaled(std::chrono::seconds(30)));
      }
      return json_response(200, {{"result", "ok"}, {"state", 1}, {"action", 0}});
    });
  }
  NeatoBackendConfig config;
  FakeTransport transport;
  FakeEnv env;
  PumpExecutor executor;
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();  // get_future() works once
};

// Declared after the backend, releases SLOW before ~NeatoBackend joins a worker it holds, also
// when an ASSERT returns early.
struct ReleaseOnExit {
  std::promise<void>& release;
  ~ReleaseOnExit() {
    try {
      release.set_value();
    } catch (const std::future_error&) {
      // the test released it already
    }
  }
};

TEST_F(NeatoBackendTest, ConfiguredOrderGivesTheIds) {
  NeatoBackend backend(executor, config, transport, env.env());
  ReleaseOnExit release_on_exit{release};
  std::optional<Result<std::vector<RobotInfo>>> got;
  backend.discover([&](Result<std::vector<RobotInfo>> r) { got = std::move(r); });
  ASSERT_TRUE(executor.pump_until([&] { return got.has_value(); }));
  ASSERT_TRUE(*got);
  ASSERT_EQ((*got)->size(), 2u);
  EXPECT_EQ((**got)[0].name, "R SLOW");
  EXPECT_EQ((**got)[1].id, 2);
  release.set_value();
}

TEST_F(NeatoBackendTest, OneSlowRobotDoesNotStallTheOthers) {
  NeatoBackend backend(executor, config, transport, env.env());
  ReleaseOnExit release_on_exit{release};
  std::atomic<bool> slow_done = false;
  std::optional<Result<RobotStatus>> fast;
  std::thread::id fast_thread;
  bool inline_call = true;
  backend.query_status(1, [&](Result<RobotStatus>) { slow_done = true; });
  backend.query_status(2, [&](Result<RobotStatus> r) {
    fast = std::move(r);
    fast_thread = std::this_thread::get_id();
  });
  inline_call = fast.has_value();
  ASSERT_TRUE(executor.pump_until([&] { return fast.has_value(); }));
  EXPECT_FALSE(inline_call);
  EXPECT_FALSE(slow_done);
  ASSERT_TRUE(*fast) << fast->error().message;
  EXPECT_EQ(fast_thread, std::this_thread::get_id());  // delivered on the executor's thread
  release.set_value();
  ASSERT_TRUE(executor.pump_until([&] { return slow_done.load(); }));
}

TEST_F(NeatoBackendTest, UnknownRobotIsNotFound) {
  release.set_value();
  NeatoBackend backend(executor, config, transport, env.env());
  std::optional<Result<void>> got;
  backend.stop_cleaning(9, [&](Result<void> r) { got = std::move(r); });
  ASSERT_TRUE(executor.pump_until([&] { return got.has_value(); }));
  ASSERT_FALSE(*got);
  EXPECT_EQ(got->error().code, Errc::NotFound);
}

// stop() calls back once the request in flight is answered, not before; then it takes no work.
TEST_F(NeatoBackendTest, StopWaitsForTheRequestInFlightThenRefusesNewWork) {
  // Before the loop, which may still call them when an ASSERT returns early.
  std::promise<void> stopped;
  std::atomic<bool> answered{false};
  std::promise<Result<void>> late;
  RealExecutor loop;
  loop.start_thread();
  NeatoBackend backend(loop, config, transport, env.env());
  ReleaseOnExit release_on_exit{release};
  loop.post([&] {
    backend.query_status(1, [&](Result<RobotStatus>) { answered = true; });  // SLOW: held
    backend.stop(std::chrono::seconds(60), [&] { stopped.set_value(); });
  });
  auto f = stopped.get_future();
  EXPECT_EQ(f.wait_for(std::chrono::milliseconds(200)), std::future_status::timeout)
      << "stopped while a request was in flight";
  release.set_value();
  ASSERT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  EXPECT_TRUE(answered);
  loop.post([&] { backend.send_to_base(2, [&](Result<void> r) { late.set_value(r); }); });
  auto l = late.get_future();
  ASSERT_EQ(l.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  Result<void> r = l.get();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Offline);
  loop.stop();
}

TEST_F(NeatoBackendTest, EstimatesUseOnlyBaseToZone) {
  release.set_value();
  auto map = parse_factory_map("4 3 2 0\nBEEB\nEEEE\nEOEE\n", "t.map");
  ASSERT_TRUE(map) << map.error().message;
  config.factory_map = std::make_shared<FactoryMap>(*map);
  config.placements = {{"SLOW", 0}, {"FAST", 1}};
  NeatoBackend backend(executor, config, transport, env.env());
  std::optional<Result<std::vector<RobotInfo>>> got;
  backend.discover([&](auto r) { got = std::move(r); });
  ASSERT_TRUE(executor.pump_until([&] { return got.has_value(); }));
  Zone zone{1, "z", {}, {2, 2, 4, 3}};
  auto e = backend.estimate(1, zone);
  ASSERT_TRUE(e) << e.error().message;
  EXPECT_EQ(e->move, 4);  // (0,0) -> (2,2)
  EXPECT_EQ(e->clean, 20);
  auto e2 = backend.estimate(2, zone);
  ASSERT_TRUE(e2);
  EXPECT_EQ(e2->move, 3);  // (3,0) -> (2,2)
  config.factory_map.reset();
  NeatoBackend no_map(executor, config, transport, env.env());
  EXPECT_EQ(no_map.estimate(1, zone).error().code, Errc::Unsupported);
}

}  // namespace
}  // namespace roboclean::neato
