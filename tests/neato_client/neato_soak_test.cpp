// Fault soak: the real Neato client (libcurl, TLS, signing, retries, reconciling) against the
// fake cloud of `roboclean sim serve` with random faults on about 10 % of requests: 5xx, 429
// with Retry-After, hangs past the client timeout, connections dropped before and after the
// command ran, malformed JSON. Every run checks: each callback exactly once, no hang, each
// command carried out at most once and reported as what happened, the work queue bounded.
//
// ctest runs a few seeds; the full set: ROBOCLEAN_SOAK_RUNS=50 build/tests/neato_soak_test
// (also ROBOCLEAN_SOAK_SEED=first seed, ROBOCLEAN_SOAK_FAULTS=share of requests).
#include <curl/curl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "base/real_executor.hpp"
#include "neato_client/neato_backend.hpp"
#include "simulator_backend/neato_server/neato_server.hpp"
#include "tests/neato_client/test_support.hpp"
#include "tests/support/eventually.hpp"

namespace roboclean::neato {
namespace {

using roboclean::testing::scaled;

class CurlEnvironment : public ::testing::Environment {
  void SetUp() override { curl_global_init(CURL_GLOBAL_DEFAULT); }
  void TearDown() override { curl_global_cleanup(); }
};
const auto* const kCurl = ::testing::AddGlobalTestEnvironment(new CurlEnvironment);

// Three robots, a zone each; 50 ms a step (scaled), so that a zone's run outlasts the client's
// timeout and its settle time: a start the cloud carries out late is still seen running.
constexpr const char* kMap =
    "10 6 3 0\n"
    "BEEEBEEEEB\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n"
    "EEEEEEEEEE\n";
const std::vector<Zone> kZones = {Zone{1, "West", {}, {0, 3, 3, 6}},
                                  Zone{2, "Middle", {}, {4, 3, 7, 6}},
                                  Zone{3, "East", {}, {7, 3, 10, 6}}};
const std::vector<std::string> kScript = {"startCleaning", "pauseCleaning", "resumeCleaning",
                                          "stopCleaning", "sendToBase"};

int64_t env_number(const char* name, int64_t fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoll(v) : fallback;
}

struct Figures {
  uint64_t runs = 0, requests = 0, commands = 0, polls = 0, succeeded = 0, failed = 0;
  uint64_t ambiguous = 0, reconciled_applied = 0, reconciled_not_applied = 0, unresolved = 0;
  uint64_t lies = 0, doubled = 0, extra_callbacks = 0, hangs = 0;
  size_t max_queue = 0;
  sim::FaultCounts faults;
};

const sim::TlsMaterial& tls() {
  static const sim::TlsMaterial m = *sim::make_tls_material({"127.0.0.1"});
  return m;
}

// One seeded run; adds to @p f and reports each broken promise as a test failure.
void soak_run(uint64_t seed, double rate, Figures& f) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  auto map = parse_factory_map(kMap, "soak.map");
  ASSERT_TRUE(map) << map.error().message;
  RealExecutor sim_loop;
  sim_loop.start_thread();
  sim::SimulatorConfig sc;
  sc.seed = seed;
  auto simulator = std::make_unique<sim::SimulatorBackend>(
      sim_loop, std::make_unique<sim::SimWorld>(*map, sc), scaled(Duration{50}));
  // An ASSERT returning early must stop sim_loop before ~SimulatorBackend, which it still ticks.
  struct StopLoop {
    RealExecutor& e;
    ~StopLoop() { e.stop(); }
  } stop_loop{sim_loop};
  sim_loop.post([&] { simulator->start(); });
  const std::string dir = ::testing::TempDir() + "/soak-" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(sim::write_tls_files(dir, tls()));

  // The client gives up after 250 ms (scaled); a hang lasts well beyond that.
  const Duration timeout = scaled(Duration{250});
  sim::NeatoServerOptions options;
  options.seed = seed;
  options.faults = {rate, seed, int32_t(timeout.count() * 2)};
  auto server = sim::NeatoServer::create(sim_loop, *simulator, kZones, tls(), options);
  ASSERT_TRUE(server) << server.error().message;
  ASSERT_TRUE((*server)->start());
  sim::NeatoServer& cloud = **server;

  NeatoBackendConfig config;
  config.beehive_url = cloud.base_url() + "/";
  config.ca_file = dir + "/ca.pem";
  config.auth = AuthMode::Token;
  config.token = cloud.token();
  config.retry = {3, Duration{1}, Duration{50}, 3, Duration{0}, Duration{300}};
  // A loaded machine may carry out a command a while after the client gave up on it.
  config.timeouts = {timeout, timeout, 1, scaled(Duration{1000}), scaled(Duration{1000})};
  for (const auto& r : cloud.robots())
    config.robots.push_back(r.serial);
  for (const Zone& z : kZones) {
    char boundary[40];
    std::snprintf(boundary, sizeof boundary, "00000000-0000-4000-8000-%012lld", (long long)z.id);
    config.zones.push_back(
        {z.id, cloud.robots()[size_t(z.id - 1)].serial, options.map_id, boundary});
  }
  testing::PumpExecutor loop;
  auto backend = std::make_unique<NeatoBackend>(loop, config);

  // The robot list first, as the allocator does (it may take a few tries through the faults).
  bool listed = false;
  for (int attempt = 0; attempt < 20 && !listed; ++attempt) {
    std::optional<Result<std::vector<RobotInfo>>> got;
    backend->discover([&](auto r) { got = std::move(r); });
    ASSERT_TRUE(loop.pump_until([&] { return got.has_value(); }, std::chrono::seconds(20)));
    listed = got->has_value() && (*got)->size() == 3;
  }
  ASSERT_TRUE(listed) << "the robot list never came through";

  // Each robot runs the script; every command goes with a status poll, as an agent polls.
  struct Step {
    std::string cmd;
    uint64_t before = 0;
    int calls = 0, poll_calls = 0;
  };
  struct Robot {
    RobotId id = 0;
    size_t next = 0;
    std::vector<Step> steps;
    bool done = false;
  };
  std::vector<Robot> robots(3);
  std::function<void(Robot&)> issue = [&](Robot& r) {
    if (r.next == kScript.size()) {
      r.done = true;
      return;
    }
    r.steps.push_back({kScript[r.next++], 0, 0, 0});
    const size_t index = r.steps.size() - 1;
    Step& s = r.steps[index];
    s.before = cloud.applied(r.id, s.cmd);
    auto after = [&, index](Result<void> result) {
      Step& st = r.steps[index];
      if (++st.calls > 1) {
        ++f.extra_callbacks;
        ADD_FAILURE() << "robot " << r.id << " " << st.cmd << ": callback called again";
        return;
      }
      ++f.commands;
      const uint64_t delta = cloud.applied(r.id, st.cmd) - st.before;
      f.max_queue = std::max(f.max_queue, backend->queued());
      if (result)
        ++f.succeeded;
      else
        ++f.failed;
      if (delta > 1) {
        ++f.doubled;
        ADD_FAILURE() << "robot " << r.id << " " << st.cmd << " carried out " << delta << " times";
      }
      const bool unsure =
          !result && (result.error().message.find("could not be read") != std::string::npos ||
                      result.error().message.find("does not tell") != std::string::npos);
      // A stop, pause or send-home may succeed without running when the robot is already
      // where it would take it; a start that succeeds must have started it.
      const bool start = st.cmd == "startCleaning";
      if ((start && result && delta == 0) || (!result && delta == 1 && !unsure)) {
        ++f.lies;
        ADD_FAILURE() << "robot " << r.id << " " << st.cmd << ": reported "
                      << (result ? "success" : "failure: " + result.error().message)
                      << ", carried out " << delta << " times";
      }
      if (st.poll_calls == 1) issue(r);
    };
    auto polled = [&, index](Result<RobotStatus>) {
      Step& st = r.steps[index];
      if (++st.poll_calls > 1) {
        ++f.extra_callbacks;
        ADD_FAILURE() << "robot " << r.id << ": poll callback called again";
        return;
      }
      ++f.polls;
      if (st.calls == 1) issue(r);
    };
    if (s.cmd == "startCleaning")
      backend->clean_zone(r.id, kZones[size_t(r.id - 1)], after);
    else if (s.cmd == "pauseCleaning")
      backend->pause(r.id, after);
    else if (s.cmd == "resumeCleaning")
      backend->resume(r.id, after);
    else if (s.cmd == "stopCleaning")
      backend->stop_cleaning(r.id, after);
    else
      backend->send_to_base(r.id, after);
    backend->query_status(r.id, polled);
  };
  for (size_t i = 0; i < robots.size(); ++i) {
    robots[i].id = RobotId(i + 1);
    robots[i].steps.reserve(kScript.size());
    issue(robots[i]);
  }
  const bool finished = loop.pump_until(
      [&] {
        return std::all_of(robots.begin(), robots.end(), [](const Robot& r) { return r.done; });
      },
      std::chrono::seconds(60));
  if (!finished) {
    ++f.hangs;
    ADD_FAILURE() << "the run did not finish in time (a callback never came)";
  }
  // Late duplicates would show up now.
  loop.pump_until([] { return false; }, std::chrono::milliseconds(20));

  const CommandStats cs = backend->client().command_stats();
  f.ambiguous += cs.ambiguous;
  f.reconciled_applied += cs.reconciled_applied;
  f.reconciled_not_applied += cs.reconciled_not_applied;
  f.unresolved += cs.unresolved;
  backend.reset();
  const sim::FaultCounts fc = cloud.fault_counts();
  f.faults.status_5xx += fc.status_5xx;
  f.faults.rate_limited += fc.rate_limited;
  f.faults.hangs += fc.hangs;
  f.faults.drops_before += fc.drops_before;
  f.faults.drops_after += fc.drops_after;
  f.faults.malformed += fc.malformed;
  f.requests += cloud.requests();
  ++f.runs;
  cloud.stop();
  sim_loop.post([&] { simulator->stop(Duration{0}, [] {}); });
  sim_loop.stop();
}

TEST(NeatoSoak, SeededRunsUnderRandomFaults) {
  const int64_t runs = env_number("ROBOCLEAN_SOAK_RUNS", 3);
  const int64_t first = env_number("ROBOCLEAN_SOAK_SEED", 1);
  const char* rate_text = std::getenv("ROBOCLEAN_SOAK_FAULTS");
  const double rate = rate_text != nullptr ? std::atof(rate_text) : 0.1;
  Figures f;
  for (int64_t i = 0; i < runs; ++i)
    soak_run(uint64_t(first + i), rate, f);
  std::cout << "neato soak: " << f.runs << " runs (seeds " << first << ".." << first + runs - 1
            << "), faults " << rate * 100 << " %\n"
            << "  requests " << f.requests << ", faults injected " << f.faults.total() << " (5xx "
            << f.faults.status_5xx << ", 429 " << f.faults.rate_limited << ", hangs "
            << f.faults.hangs << ", dropped before " << f.faults.drops_before << ", dropped after "
            << f.faults.drops_after << ", malformed " << f.faults.malformed << ")\n"
            << "  commands " << f.commands << " (succeeded " << f.succeeded << ", failed "
            << f.failed << "), polls " << f.polls << "\n"
            << "  unclear replies " << f.ambiguous << ": reconciled as carried out "
            << f.reconciled_applied << ", as not carried out " << f.reconciled_not_applied
            << ", unresolved " << f.unresolved << "\n"
            << "  wrong reports " << f.lies << ", doubled " << f.doubled << ", extra callbacks "
            << f.extra_callbacks << ", hung runs " << f.hangs << ", max queued jobs " << f.max_queue
            << "\n";
  EXPECT_EQ(f.runs, uint64_t(runs));
  EXPECT_EQ(f.commands, uint64_t(runs) * 3 * kScript.size());
  EXPECT_LE(f.max_queue, 6u);  // two per robot at most: the queue cannot grow
  if (rate > 0) {
    EXPECT_GT(f.faults.total(), 0u) << "the faults must have happened";
  }
}

}  // namespace
}  // namespace roboclean::neato
