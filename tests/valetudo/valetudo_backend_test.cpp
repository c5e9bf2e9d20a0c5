// The Valetudo backend end to end: the real client (libcurl, plain HTTP on loopback) against
// the stand-in of `roboclean sim valetudo` over the simulator: zone cleans that clean, pause
// and resume, a full bin's event, refusals, a changed map, an unreachable robot, credentials,
// lost answers.
#include "valetudo_client/valetudo_backend.hpp"

#include <curl/curl.h>
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <future>

#include "base/real_executor.hpp"
#include "simulator_backend/valetudo_server/valetudo_server.hpp"
#include "tests/neato_client/test_support.hpp"
#include "tests/support/eventually.hpp"
#include "tests/valetudo/stand_in.hpp"

namespace roboclean::valetudo {
namespace {

using roboclean::testing::scaled;
using namespace std::chrono_literals;

// Once per process, on the main thread before any thread of the tests starts, as robocleand's
// main does: libcurl, and spdlog's registry (a function-local static inside libspdlog, made on
// first use: made first on two of our threads at once, ThreadSanitizer cannot see its guard).
class CurlEnvironment : public ::testing::Environment {
  void SetUp() override {
    curl_global_init(CURL_GLOBAL_DEFAULT);
    spdlog::default_logger_raw();
  }
  void TearDown() override { curl_global_cleanup(); }
};
const auto* const kCurl = ::testing::AddGlobalTestEnvironment(new CurlEnvironment);

using namespace stand_in;

class ValetudoBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    factory_ = two_robot_floor();
    sim_loop_.start_thread();
  }
  void TearDown() override {
    backend_.reset();
    if (server_) server_->stop();
    sim_loop_.stop();
  }

  void start(sim::ValetudoServerOptions so = {}, std::string password = {}) {
    so.keep_alive_seconds = 1;  // stop() waits for idle connections to close
    // Well inside the client's idle timeout, as Valetudo's 5 s are inside our 15 s.
    so.stream_keep_alive = std::min(so.stream_keep_alive, Duration{500});
    sim_ = std::make_unique<sim::SimulatorBackend>(
        sim_loop_, std::make_unique<sim::SimWorld>(*factory_, sim::SimulatorConfig{}), step_);
    sim_loop_.post([this] { sim_->start(); });
    server_ = std::make_unique<sim::ValetudoServer>(sim_loop_, *sim_, so);
    ASSERT_TRUE(server_->start());
    config_ = stand_in_config(*server_, factory_, so, password);
    curl_ = stand_in_curl(config_);
    backend_ = std::make_unique<ValetudoBackend>(loop_, config_, *curl_.transport, *curl_.events,
                                                 neato::Environment::system());
  }

  Result<RobotStatus> status(RobotId id) {
    std::optional<Result<RobotStatus>> got;
    backend_->query_status(id, [&](Result<RobotStatus> r) { got = std::move(r); });
    EXPECT_TRUE(loop_.pump_until([&] { return got.has_value(); }, 10s));
    return got ? *got : fail(Errc::Timeout, "no answer");
  }
  template <class Call>
  Result<void> command(Call call) {
    std::optional<Result<void>> got;
    call([&](Result<void> r) { got = std::move(r); });
    EXPECT_TRUE(loop_.pump_until([&] { return got.has_value(); }, 10s));
    return got ? *got : fail(Errc::Timeout, "no answer");
  }
  // Polls until @p pred holds for robot @p id's status.
  bool wait_status(RobotId id, const std::function<bool(const RobotStatus&)>& pred,
                   std::chrono::milliseconds within = 10s) {
    return roboclean::testing::eventually(
        [&] {
          auto s = status(id);
          return s && pred(*s);
        },
        within);
  }
  bool zone_cleaned(const Rect& r) {
    std::promise<bool> p;
    sim_loop_.post([&] {
      const sim::SimWorld& w = sim_->world();
      bool all = true;
      for (int32_t y = r.y0; y < r.y1; ++y)
        for (int32_t x = r.x0; x < r.x1; ++x)
          all = all && w.cleaned_at(w.grid().index({x, y})) >= 0;
      p.set_value(all);
    });
    return p.get_future().get();
  }

  std::shared_ptr<const FactoryMap> factory_;
  // A simulated step: slow enough that a poll sees a run, and that the robot moves little
  // between a map read and the test's look at the simulator, on a loaded machine too.
  Duration step_{100};
  RealExecutor sim_loop_;
  std::unique_ptr<sim::SimulatorBackend> sim_;
  std::unique_ptr<sim::ValetudoServer> server_;
  ValetudoBackendConfig config_;
  StandInCurl curl_;
  neato::testing::PumpExecutor loop_;
  std::unique_ptr<ValetudoBackend> backend_;
};

TEST_F(ValetudoBackendTest, AZoneCleanCleansTheZoneInEachRobotsOwnFrameAndTheRobotComesHome) {
  start();
  ASSERT_NE(server_->frame(1).quarter_turns, server_->frame(2).quarter_turns);
  for (auto [id, zone] : {std::pair{RobotId(1), kWest}, std::pair{RobotId(2), kEast}}) {
    SCOPED_TRACE(zone.name);
    auto r = command([&](auto cb) { backend_->clean_zone(id, zone, cb); });
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(server_->applied(id, "zone"), 1u);
    ASSERT_TRUE(wait_status(id, [&](const RobotStatus& s) { return is_cleaning(s); }));
    auto during = status(id);
    ASSERT_TRUE(during);
    EXPECT_EQ(during->zone, zone.id);
    ASSERT_TRUE(wait_status(
        id, [](const RobotStatus& s) { return s.state == RobotState::Idle && s.docked; }, 60s));
    EXPECT_TRUE(zone_cleaned(zone.rect));
  }
}

TEST_F(ValetudoBackendTest, TheLiveFloorShowsTheRobotWhereItsMapSaysItIs) {
  start();
  ASSERT_TRUE(command([&](auto cb) { backend_->clean_zone(2, kEast, cb); }));
  ASSERT_TRUE(wait_status(2, [](const RobotStatus& s) { return is_cleaning(s); }));
  ASSERT_TRUE(status(1));
  ASSERT_TRUE(status(2));
  auto spots = backend_->robot_spots();
  ASSERT_EQ(spots.size(), 2u);
  const auto& s2 = spots[1];
  EXPECT_EQ(s2.robot, 2);
  // The simulator's truth, read just after: the robot moves one cell a step at most.
  std::promise<Cell> where;
  sim_loop_.post([&] { where.set_value(sim_->world().position(2)); });
  const Cell now = where.get_future().get();
  EXPECT_LE(std::abs(now.x - s2.cell.x) + std::abs(now.y - s2.cell.y), 3)
      << s2.cell.x << "," << s2.cell.y << " vs " << now.x << "," << now.y;
  EXPECT_EQ(spots[0].cell, (Cell{0, 0}));  // robot 1 on its base
  EXPECT_EQ(spots[0].phase, "docked");
}

TEST_F(ValetudoBackendTest, PauseResumeAndHome) {
  start();
  ASSERT_TRUE(command([&](auto cb) { backend_->clean_zone(1, kWest, cb); }));
  ASSERT_TRUE(command([&](auto cb) { backend_->pause(1, cb); }));
  auto paused = status(1);
  ASSERT_TRUE(paused);
  EXPECT_EQ(paused->state, RobotState::Paused);
  ASSERT_TRUE(command([&](auto cb) { backend_->resume(1, cb); }));
  EXPECT_TRUE(wait_status(1, [](const RobotStatus& s) { return s.state == RobotState::Busy; }));
  ASSERT_TRUE(command([&](auto cb) { backend_->send_to_base(1, cb); }));
  EXPECT_TRUE(wait_status(
      1, [](const RobotStatus& s) { return s.docked; }, 60s));
  EXPECT_TRUE(command([&](auto cb) { backend_->find_me(1, cb); }));
}

TEST_F(ValetudoBackendTest, AFullBinEventTakesTheRobotOutOfServiceUntilItIsDismissed) {
  start();
  std::promise<Result<void>> filled;
  sim_loop_.post([&] { filled.set_value(sim_->world().fill_bin(1)); });
  ASSERT_TRUE(filled.get_future().get());
  auto full = status(1);
  ASSERT_TRUE(full);
  EXPECT_EQ(full->state, RobotState::Error);
  EXPECT_EQ(full->error, kErrorBinFull);
  EXPECT_EQ(full->alert, kAlertBinFull);
  EXPECT_TRUE(status(2) && status(2)->state == RobotState::Idle);  // the others work on
  ASSERT_TRUE(command([&](auto cb) { backend_->bin_emptied(1, cb); }));
  EXPECT_EQ(server_->applied(1, "dismiss"), 1u);
  auto emptied = status(1);
  ASSERT_TRUE(emptied);
  EXPECT_EQ(emptied->state, RobotState::Idle);
  EXPECT_TRUE(emptied->error.empty()) << emptied->error;
}

TEST_F(ValetudoBackendTest, ARefusalIsARejectedErrorNamingTheRobot) {
  start();
  server_->refuse_next(1, "Error code -1");
  auto r = command([&](auto cb) { backend_->clean_zone(1, kWest, cb); });
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
  EXPECT_NE(r.error().message.find("robot 1 (" + server_->url(1) + ")"), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("Error code -1"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("not carried out"), std::string::npos) << r.error().message;
  EXPECT_EQ(server_->applied(1, "zone"), 0u);
  EXPECT_TRUE(command([&](auto cb) { backend_->clean_zone(1, kWest, cb); }));  // next one runs
}

TEST_F(ValetudoBackendTest, AChangedMapRefusesZoneCleansUntilTheRobotIsCalibratedAgain) {
  start();
  ASSERT_TRUE(status(1));  // the map it was calibrated on: "1"
  server_->set_map_id(1, "2");
  auto out = status(1);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->state, RobotState::Error);  // out of service, on the dashboard
  EXPECT_EQ(out->error, "map changed (map id 2, calibrated on 1): calibrate again");
  auto r = command([&](auto cb) { backend_->clean_zone(1, kWest, cb); });
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Errc::Rejected);
  EXPECT_NE(r.error().message.find("map changed (map id 2, calibrated on 1)"), std::string::npos)
      << r.error().message;
  EXPECT_EQ(server_->applied(1, "zone"), 0u);
  EXPECT_TRUE(command([&](auto cb) { backend_->clean_zone(2, kEast, cb); }));  // others go on
}

TEST_F(ValetudoBackendTest, AnUnreachableRobotIsOfflineInTimeAndHoldsNoOtherRobot) {
  start();
  server_->set_reachable(2, false);
  std::optional<Result<RobotStatus>> one, two;
  backend_->query_status(2, [&](Result<RobotStatus> r) { two = std::move(r); });
  backend_->query_status(1, [&](Result<RobotStatus> r) { one = std::move(r); });
  ASSERT_TRUE(loop_.pump_until([&] { return one.has_value(); }, 5s));
  EXPECT_TRUE(*one);
  EXPECT_FALSE(two.has_value()) << "robot 2 answered while unreachable";
  ASSERT_TRUE(loop_.pump_until([&] { return two.has_value(); }, 5s));
  ASSERT_FALSE(*two);
  EXPECT_EQ(two->error().code, Errc::Offline) << two->error().message;
  server_->set_reachable(2, true);
  EXPECT_TRUE(status(2));
}

TEST_F(ValetudoBackendTest, WrongCredentialsAreRefusedAndThePasswordIsNeverInTheError) {
  start({"127.0.0.1", 0, "fleet", "right-horse-battery", 5, 1}, "wrong-staple");
  auto s = status(1);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Errc::Rejected);
  EXPECT_NE(s.error().message.find("credentials"), std::string::npos) << s.error().message;
  EXPECT_EQ(s.error().message.find("wrong-staple"), std::string::npos);
}

TEST_F(ValetudoBackendTest, TheRightCredentialsGetThrough) {
  start({"127.0.0.1", 0, "fleet", "right-horse-battery", 5, 1});
  EXPECT_TRUE(status(1));
}

TEST_F(ValetudoBackendTest, AZoneCleanWhoseAnswerIsLostIsSettledFromTheStateNotSentAgain) {
  step_ = Duration{400};  // the run must outlast the client's wait and the settle time
  start();
  ASSERT_TRUE(status(1));
  // The robot takes the request only after the client gave up on it.
  server_->slow_next(1, scaled(900ms));
  auto r = command([&](auto cb) { backend_->clean_zone(1, kWest, cb); });
  EXPECT_EQ(server_->applied(1, "zone"), 1u);
  ASSERT_TRUE(r) << r.error().message;
}

// The state streams (SSE). The agents' hint: a robot whose pushed state changed.
class ValetudoStreamTest : public ValetudoBackendTest {
 protected:
  void follow() {
    backend_->on_status_changed([this](RobotId id) { changed_.push_back(id); });
    backend_->start();
    ASSERT_TRUE(roboclean::testing::eventually(
        [&] { return server_->open_streams(1) == 1 && server_->open_streams(2) == 1; }, 10s));
  }
  size_t changes(RobotId id) const {
    return size_t(std::count(changed_.begin(), changed_.end(), id));
  }
  bool pump_until_changes(RobotId id, size_t n) {
    return loop_.pump_until([&] { return changes(id) >= n; }, scaled(10s));
  }
  std::vector<RobotId> changed_;
};

TEST_F(ValetudoStreamTest, APushedStateChangeWakesTheRobotsAgentWithoutAPoll) {
  start();
  follow();
  // On connecting, each robot's first push is news.
  ASSERT_TRUE(pump_until_changes(1, 1));
  ASSERT_TRUE(pump_until_changes(2, 1));
  ASSERT_TRUE(command([&](auto cb) { backend_->clean_zone(1, kWest, cb); }));
  // Cleaning, then coming home: each one a change, with no poll in between (docked again comes
  // after the whole run, seconds later).
  EXPECT_TRUE(pump_until_changes(1, 3)) << changes(1);
  EXPECT_GT(backend_->stream_counts(1).events, 0u);
  // Robot 2 stood on its base the whole time: its pushes (the battery) woke nobody.
  EXPECT_EQ(changes(2), 1u);
  EXPECT_EQ(backend_->stream_counts(1).bad_events, 0u);
}

TEST_F(ValetudoStreamTest, ARobotThatDoesNotPushIsPolledAsBefore) {
  sim::ValetudoServerOptions so;
  so.push_attributes = false;  // as the real mock robot
  so.stream_keep_alive = Duration{200};
  start(so);
  follow();
  ASSERT_TRUE(command([&](auto cb) { backend_->clean_zone(1, kWest, cb); }));
  EXPECT_TRUE(wait_status(1, [](const RobotStatus& s) { return is_cleaning(s); }));
  loop_.pump_until([] { return false; }, 500ms);
  EXPECT_TRUE(changed_.empty());
  // Kept open by its keep-alives: no reconnects.
  EXPECT_EQ(backend_->stream_counts(1).connects, 1u);
  EXPECT_EQ(backend_->stream_counts(1).events, 0u);
}

TEST_F(ValetudoStreamTest, ALostStreamIsOpenedAgainAndPushesAgain) {
  start();
  follow();
  ASSERT_TRUE(pump_until_changes(1, 1));
  server_->drop_streams(1);
  ASSERT_TRUE(roboclean::testing::eventually(
      [&] { return backend_->stream_counts(1).connects >= 2 && server_->open_streams(1) == 1; },
      10s));
  const size_t before = changes(1);
  ASSERT_TRUE(command([&](auto cb) { backend_->clean_zone(1, kWest, cb); }));
  EXPECT_TRUE(pump_until_changes(1, before + 2)) << changes(1);
}

TEST_F(ValetudoStreamTest, AStreamThatFallsSilentIsGivenUpAndOpenedAgain) {
  start();
  follow();
  ASSERT_TRUE(pump_until_changes(1, 1));
  server_->set_reachable(1, false);  // no keep-alive either: the idle timeout must see it
  ASSERT_TRUE(roboclean::testing::eventually(
      [&] { return backend_->stream_counts(1).connects >= 2; }, scaled(10s)));
  server_->set_reachable(1, true);
  ASSERT_TRUE(
      roboclean::testing::eventually([&] { return server_->open_streams(1) == 1; }, scaled(20s)));
  const size_t before = changes(1);
  ASSERT_TRUE(command([&](auto cb) { backend_->clean_zone(1, kWest, cb); }));
  EXPECT_TRUE(pump_until_changes(1, before + 2)) << changes(1);
}

TEST_F(ValetudoStreamTest, TheStreamNeedsTheCredentialsToo) {
  sim::ValetudoServerOptions so;
  so.username = "fleet";
  so.password = "stream-secret";
  start(so);
  follow();
  EXPECT_TRUE(pump_until_changes(1, 1));
}

}  // namespace
}  // namespace roboclean::valetudo
