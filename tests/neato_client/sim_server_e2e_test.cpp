// End to end: NeatoBackend (libcurl, TLS, signing) against `sim serve`'s server and simulator.
#include <curl/curl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <thread>

#include "base/real_executor.hpp"
#include "neato_client/curl_transport.hpp"
#include "neato_client/neato_backend.hpp"
#include "neato_client/signing.hpp"
#include "simulator_backend/neato_server/neato_server.hpp"
#include "tests/neato_client/test_support.hpp"
#include "tests/support/eventually.hpp"

namespace roboclean::neato {
namespace {

using nlohmann::json;

class CurlEnvironment : public ::testing::Environment {
  void SetUp() override { curl_global_init(CURL_GLOBAL_DEFAULT); }
  void TearDown() override { curl_global_cleanup(); }
};
const auto* const kCurl = ::testing::AddGlobalTestEnvironment(new CurlEnvironment);

// Two robots on a small floor; one step of the simulator every 2 ms.
constexpr const char* kMap =
    "8 5 2 0\n"
    "BEEEEEEB\n"
    "EEEEEEEE\n"
    "EEOOEEEE\n"
    "EEEEEEEE\n"
    "EEEEEEEE\n";

class SimServerTest : public ::testing::Test {
 public:
  void SetUp() override {
    auto map = parse_factory_map(kMap, "e2e.map");
    ASSERT_TRUE(map) << map.error().message;
    factory = std::make_shared<FactoryMap>(*map);
    sim_loop.start_thread();
    sim = std::make_unique<sim::SimulatorBackend>(
        sim_loop, std::make_unique<sim::SimWorld>(*map, rates), Duration{2});
    sim_loop.post([this] { sim->start(); });
    auto made = sim::make_tls_material({"127.0.0.1"});
    ASSERT_TRUE(made);
    tls = *made;
    dir = ::testing::TempDir() + "/e2e-" + std::to_string(::getpid());
    std::filesystem::create_directories(dir);
    ASSERT_TRUE(sim::write_tls_files(dir, tls));
    auto s = sim::NeatoServer::create(sim_loop, *sim, {Zone{1, "Line 1", {}, {4, 3, 6, 5}}}, tls,
                                      {{}, "neato", "2024-01-01T00:00:00Z", 7, false, {}});
    ASSERT_TRUE(s) << s.error().message;
    server = std::move(*s);
    ASSERT_TRUE(server->start());
    config.beehive_url = server->base_url() + "/";
    config.ca_file = dir + "/ca.pem";
    config.email = server->email();
    config.password = server->password();
    config.retry = {3, Duration{1}, Duration{5}, 3, Duration{60'000}, Duration{3'600'000}};
    using roboclean::testing::scaled;  // TLS handshakes are slow under the sanitizers
    config.timeouts = {scaled(Duration{2000}), scaled(Duration{1500}), 1, scaled(Duration{1000})};
    config.factory_map = factory;
    config.create_boundaries = true;
    config.zones = {{1, server->robots()[0].serial, "2024-01-01T00:00:00Z",
                     "00000000-0000-4000-8000-000000000001"}};
  }
  void TearDown() override {
    backend.reset();  // closes the client's connections before the server stops
    if (server) server->stop();
    sim_loop.post([this] { sim->stop(Duration{0}, [] {}); });
    sim_loop.stop();
  }
  NeatoBackend& make_backend() {
    backend = std::make_unique<NeatoBackend>(agents, config);
    return *backend;
  }
  template <class T>
  T wait(const std::function<void(std::function<void(T)>)>& start) {
    std::optional<T> got;
    start([&](T r) { got = std::move(r); });
    EXPECT_TRUE(agents.pump_until([&] { return got.has_value(); }));
    return std::move(*got);
  }
  Result<RobotStatus> status(RobotId id) {
    return wait<Result<RobotStatus>>([&](auto cb) { backend->query_status(id, cb); });
  }

  sim::SimulatorConfig rates;
  std::shared_ptr<FactoryMap> factory;
  RealExecutor sim_loop;
  std::unique_ptr<sim::SimulatorBackend> sim;
  std::string dir;
  sim::TlsMaterial tls;
  std::unique_ptr<sim::NeatoServer> server;
  NeatoBackendConfig config;
  testing::PumpExecutor agents;
  std::unique_ptr<NeatoBackend> backend;
};

// Runs a zone clean to the end: busy on that zone, then home and idle again.
void clean_to_the_end(SimServerTest& t, NeatoBackend& b, RobotId id, const Zone& zone) {
  auto started = t.wait<Result<void>>([&](auto cb) { b.clean_zone(id, zone, cb); });
  ASSERT_TRUE(started) << started.error().message;
  bool saw_zone = false;
  std::string failure;
  std::optional<RobotStatus> last;
  // Bounded by time, not by a count of polls: under the sanitizers a poll is many times slower.
  // A run that ends between two polls still shows its run-end alert, as the agents rely on.
  bool ended = roboclean::testing::eventually(
      [&] {
        auto s = t.status(id);
        if (!s) {
          failure = s.error().message;
          return true;
        }
        last = *s;
        if (s->state == RobotState::Busy && s->zone == zone.id) saw_zone = true;
        bool finished = saw_zone || s->alert == "clean_completed_to_start";
        return finished && s->state == RobotState::Idle;
      },
      std::chrono::seconds(60));
  ASSERT_TRUE(failure.empty()) << failure;
  ASSERT_TRUE(ended) << "the robot never finished zone " << zone.id << " (saw it: " << saw_zone
                     << ")";
  EXPECT_TRUE(last->docked);
  EXPECT_EQ(last->alert, "clean_completed_to_start");
}

TEST_F(SimServerTest, WholeZoneCleanThroughAConfiguredBoundary) {
  config.auth = AuthMode::Password;
  auto& b = make_backend();
  auto robots = wait<Result<std::vector<RobotInfo>>>([&](auto cb) { b.discover(cb); });
  ASSERT_TRUE(robots) << robots.error().message;
  ASSERT_EQ(robots->size(), 2u);
  clean_to_the_end(*this, b, 1, Zone{1, "Line 1", {}, {4, 3, 6, 5}});
  // The world belongs to the simulator's thread: read it there, and wait for the answer.
  auto cells = std::make_shared<std::atomic<int64_t>>(-1);
  sim_loop.post([this, cells] { *cells = sim->world().stats(1).cleaned_cells; });
  ASSERT_TRUE(roboclean::testing::eventually([&] { return *cells >= 0; }, std::chrono::seconds(5)))
      << "the simulator thread answered";
  EXPECT_EQ(*cells, 4);
  EXPECT_EQ(b.client().login_count(), 1u);
  // Many polls, one connection per channel: handshakes stay near connections.
  EXPECT_LE(server->handshakes(), 3u);
}

TEST_F(SimServerTest, ZoneCleanThroughABoundaryTheClientCreates) {
  config.auth = AuthMode::Token;
  config.token = server->token();
  auto& b = make_backend();
  clean_to_the_end(*this, b, 2, Zone{5, "Dock 5", {}, {1, 3, 3, 4}});
  EXPECT_EQ(b.estimate(2, Zone{5, "Dock 5", {}, {1, 3, 3, 4}}).error().code, Errc::Unsupported);
}

// A battery that covers a tenth of the floor: the house clean every Neato client sends
// (startCleaning, category 2) is taken and done in legs, recharging between them.
class SimServerSmallBatteryTest : public SimServerTest {
 public:
  SimServerSmallBatteryTest() {
    rates.drain_per_clean_step = 1.0;
    rates.charge_per_step = 20.0;
  }
};

TEST_F(SimServerSmallBatteryTest, AHouseCleanBiggerThanOneChargeIsDoneInLegs) {
  config.auth = AuthMode::Token;
  config.token = server->token();
  auto& b = make_backend();
  auto started = b.client().command(1, "startCleaning");
  ASSERT_TRUE(started) << started.error().message;
  bool done = roboclean::testing::eventually(
      [&] {
        auto s = status(1);
        return s && s->state == RobotState::Idle && s->alert == "clean_completed_to_start";
      },
      std::chrono::seconds(60));
  ASSERT_TRUE(done);
  auto stats = std::make_shared<std::atomic<int64_t>>(-1);
  auto cells = std::make_shared<std::atomic<int64_t>>(-1);
  sim_loop.post([this, stats, cells] {
    *cells = sim->world().stats(1).cleaned_cells;
    *stats = sim->world().stats(1).recharges;
  });
  ASSERT_TRUE(roboclean::testing::eventually([&] { return *stats >= 0; }, std::chrono::seconds(5)));
  EXPECT_GE(*stats, 3) << "recharged between legs";
  EXPECT_EQ(*cells, 38) << "every free cell of the floor";
}

// A zone changed at run time: the boundary RoboClean made for it, and the one configured for
// another, follow the new rectangle on the cloud; the robot then cleans the new one.
TEST_F(SimServerTest, AChangedZoneMovesItsBoundaryOnTheRobot) {
  config.auth = AuthMode::Token;
  config.token = server->token();
  auto& b = make_backend();
  const Zone dock{5, "Dock 5", {}, {1, 3, 3, 4}};
  clean_to_the_end(*this, b, 2, dock);  // makes "RoboClean 5 Dock 5" on robot 2
  auto update = [&](const Zone& z) {
    std::map<RobotId, Result<bool>> answers;
    b.update_zone(z, [&](RobotId r, Result<bool> ok) { answers.emplace(r, std::move(ok)); });
    EXPECT_TRUE(agents.pump_until([&] { return answers.size() == 2; }));
    return answers;
  };
  const Zone wider{5, "Dock five", {}, {1, 3, 4, 5}};
  auto answers = update(wider);
  ASSERT_TRUE(answers.at(2)) << answers.at(2).error().message;
  EXPECT_TRUE(*answers.at(2));  // robot 2 had it
  ASSERT_TRUE(answers.at(1)) << answers.at(1).error().message;
  EXPECT_FALSE(*answers.at(1));  // robot 1 never cleaned zone 5
  auto stored = b.client().get_map_boundaries(2, "2024-01-01T00:00:00Z");
  ASSERT_TRUE(stored) << stored.error().message;
  const json want = zone_boundary(wider, factory->grid);
  int ours = 0;
  for (const auto& bd : *stored) {
    if (!is_zone_boundary_name(bd.value("name", ""), 5)) continue;
    ++ours;
    EXPECT_EQ(bd["name"], "RoboClean 5 Dock five");
    EXPECT_EQ(bd["vertices"], want["vertices"]);
  }
  EXPECT_EQ(ours, 1);                  // changed in place, not added
  EXPECT_FALSE(*update(wider).at(2));  // nothing left to change

  // The configured boundary of zone 1 keeps its id and name, and takes the new rectangle.
  const Zone line{1, "Line 1", {}, {4, 3, 7, 5}};
  EXPECT_TRUE(*update(line).at(1));
  auto on_one = b.client().get_map_boundaries(1, "2024-01-01T00:00:00Z");
  ASSERT_TRUE(on_one);
  for (const auto& bd : *on_one) {
    if (bd.value("id", "") != "00000000-0000-4000-8000-000000000001") continue;
    EXPECT_EQ(bd["name"], "Line 1");
    EXPECT_EQ(bd["vertices"], zone_boundary(line, factory->grid)["vertices"]);
  }
  // And the robot cleans the new rectangle: 6 cells more than the 2 of the first run.
  clean_to_the_end(*this, b, 2, wider);
  auto cells = std::make_shared<std::atomic<int64_t>>(-1);
  sim_loop.post([this, cells] { *cells = sim->world().stats(2).cleaned_cells; });
  ASSERT_TRUE(roboclean::testing::eventually([&] { return *cells >= 0; }, std::chrono::seconds(5)));
  EXPECT_EQ(*cells, 2 + 6);
}

TEST_F(SimServerTest, CloudRepliesForBadSignatureUnknownSerialAndOfflineRobot) {
  config.auth = AuthMode::Token;
  config.token = server->token();
  CurlTransport curl(curl_options(config));
  NeatoRobot robot{server->robots()[0].serial, "", "", "WRONGKEY", server->base_url(), {}};
  const std::string body = nucleo_body("getRobotState", nullptr);
  auto bad = curl.perform(nucleo_request(robot, "neato", body, http_date(TimePoint{})));
  ASSERT_TRUE(bad) << bad.error().message;
  EXPECT_EQ(bad->status, 404);
  EXPECT_NE(bad->body.find("Could not find robot_serial"), std::string::npos);
  robot.serial = "OPS00000-000000000000";
  auto unknown = curl.perform(nucleo_request(robot, "neato", body, http_date(TimePoint{})));
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  robot = {server->robots()[0].serial, "", "", server->robots()[0].secret_key,
           server->base_url(),         {}};
  auto de_date = nucleo_request(robot, "neato", body, "Di, 15 Sep 2015 15:25:12 GMT");
  auto localised = curl.perform(de_date);
  ASSERT_TRUE(localised);
  EXPECT_EQ(localised->status, 400);

  make_backend();
  sim_loop.post([&] { (void)sim->world().set_online(1, false); });
  auto off = status(1);
  ASSERT_FALSE(off);
  EXPECT_EQ(off.error().code, Errc::Offline);
  EXPECT_TRUE(status(2));
}

TEST_F(SimServerTest, InjectedFaults) {
  config.auth = AuthMode::Token;
  config.token = server->token();
  auto& b = make_backend();
  const std::string serial = server->robots()[0].serial;
  ASSERT_TRUE(status(1));
  server->inject({sim::Fault::Kind::Status, serial, 2, 0, 503});
  EXPECT_TRUE(status(1));  // two 503s, then the third attempt works
  server->inject({sim::Fault::Kind::Drop, serial, 1, 0, 0});
  EXPECT_TRUE(status(1));  // a dropped connection is retried
  server->inject({sim::Fault::Kind::Malformed, serial, 1, 0, 0});
  auto m = status(1);
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, Errc::Protocol);
  server->inject({sim::Fault::Kind::Status, serial, 3, 0, 500});
  auto down = status(1);
  ASSERT_FALSE(down);
  EXPECT_EQ(down.error().code, Errc::Transport);
  server->inject({sim::Fault::Kind::Delay, serial, 1, 100, 0});
  EXPECT_TRUE(status(1));
  (void)b;
}

// `sim serve --keep-alive 0` (the poll bench's fresh-connection mode): the server closes a
// connection once no request waits on it, so two requests a moment apart open two; with the
// default keep-alive they share one.
TEST_F(SimServerTest, WithoutKeepAliveEveryRequestOpensItsOwnConnection) {
  sim::NeatoServerOptions options;
  options.https.keep_alive_seconds = 0;
  auto closing = sim::NeatoServer::create(sim_loop, *sim, {}, tls, options);
  ASSERT_TRUE(closing) << closing.error().message;
  ASSERT_TRUE((*closing)->start());
  auto connections_for_two_requests = [&](const std::string& base_url) {
    CurlTransport transport(curl_options(config));
    for (int i = 0; i < 2; ++i) {
      auto r = transport.perform({"GET", base_url + "/robots", {}, "", "probe"});
      EXPECT_TRUE(r) << (r ? "" : r.error().message);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return transport.stats().connections;
  };
  EXPECT_EQ(connections_for_two_requests((*closing)->base_url()), 2U);
  EXPECT_EQ(connections_for_two_requests(server->base_url()), 1U);
  (*closing)->stop();
}

}  // namespace
}  // namespace roboclean::neato
