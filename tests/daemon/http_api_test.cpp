// HttpApi on a real executor and controller (fake fleet, memory store) over TCP port 0: hostile
// bytes get a 400 the client can parse, limits hold before the body is read, handlers that throw
// answer 500 and the server goes on, event streams are capped, a change that timed out waiting
// for the loop is never applied, remote listening and foreign Host headers are refused.
#include "daemon/api/http_api.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <future>
#include <nlohmann/json.hpp>

#include "base/caught.hpp"
#include "base/real_executor.hpp"
#include "daemon/api/safe_text.hpp"
#include "tests/agents/fake_fleet.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/raw_http.hpp"

namespace {

using namespace roboclean;
using namespace roboclean::api;
using namespace roboclean::testing;
using namespace std::chrono_literals;
using nlohmann::json;
using ::testing::HasSubstr;

class FakeIntake final : public TaskIntakePort {
 public:
  explicit FakeIntake(FakeFleet& fleet) : fleet_(fleet) {}
  Result<TaskRecord> submit(TaskRequest request, const std::string& = {}) override {
    if (throw_next.exchange(false)) throw std::runtime_error("injected \xff failure");
    return fleet_.submit(request);
  }
  std::atomic<bool> throw_next{false};

 private:
  FakeFleet& fleet_;
};

std::shared_ptr<const FactoryMap> small_map(CellKind corner) {
  auto m = std::make_shared<FactoryMap>();
  std::vector<CellKind> cells(16, CellKind::Empty);
  cells[0] = CellKind::Base;
  cells[15] = corner;
  m->grid = Grid(4, 4, cells);
  m->robot_count = 1;
  return m;
}

class HttpApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fleet_.zone_list.push_back(Zone{2, "Mixing", {}, Rect{0, 0, 1, 1}});
    info_.map = small_map(CellKind::Empty);
    executor_.start_thread();
  }
  void TearDown() override {
    if (http_) http_->stop();
    executor_.stop();
  }
  void start(ApiSettings settings = {}, Duration loop_timeout = HttpApi::kLoopTimeout) {
    if (settings.listen.size() == 1 && settings.listen[0].port == 8377) {
      settings.listen = {Endpoint::tcp("127.0.0.1", 0)};
    }
    http_ = std::make_unique<HttpApi>(executor_, controller_, hub_, metrics_, "secret-token");
    http_->set_loop_timeout(loop_timeout);
    auto endpoints = http_->start(settings);
    ASSERT_TRUE(endpoints) << endpoints.error().message;
    port_ = uint16_t(std::stoi(endpoints->front().substr(endpoints->front().rfind(':') + 1)));
  }
  std::string exchange(const std::string& request, std::chrono::milliseconds t = 5s) {
    return raw_exchange(port_, request, t);
  }
  std::string get(const std::string& target, const std::string& headers = "") {
    return exchange("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + headers + "\r\n");
  }
  std::string post_task(const std::string& body, const std::string& headers = "") {
    return exchange(
        "POST /api/v1/tasks HTTP/1.1\r\nHost: 127.0.0.1\r\n"
        "Authorization: Bearer secret-token\r\nContent-Type: application/json\r\n"
        "Content-Length: " +
        std::to_string(body.size()) + "\r\n" + headers + "\r\n" + body);
  }
  std::string get_with_host(const std::string& host) {
    return exchange("GET /api/v1/status HTTP/1.1\r\nHost: " + host + "\r\n\r\n");
  }
  // What the fake fleet was given, read on the loop (the fleet belongs to it).
  size_t submitted() {
    std::promise<size_t> n;
    executor_.post([&] { n.set_value(fleet_.submitted.size()); });
    return n.get_future().get();
  }
  bool healthy() { return status_of(get("/healthz")) == 200; }
  // The body must be JSON that a strict parser takes: no raw invalid bytes in it.
  static json parsed_body(const std::string& response) {
    return json::parse(body_of(response), nullptr, false);
  }

  RealExecutor executor_;
  FakeFleet fleet_;
  FakeIntake intake_{fleet_};
  std::unique_ptr<store::Store> store_ = store::make_memory_store();
  Metrics metrics_;
  ServiceInfo info_;
  Controller controller_{executor_, fleet_, *store_, intake_, metrics_, info_, Duration(3600'000)};
  EventHub hub_;
  std::unique_ptr<HttpApi> http_;
  uint16_t port_ = 0;
};

TEST(SafeText, ValidatesQuotesAndDumpsAnyBytes) {
  EXPECT_TRUE(is_valid_utf8("Zone é ✓ 😀"));
  for (std::string bad : {"\xff", "\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80",
                          "ok\xe2\x82", "\x80"}) {
    EXPECT_FALSE(is_valid_utf8(bad)) << quote_bytes(bad);
  }
  EXPECT_EQ(quote_bytes("a\xff\x01z é"), "a\\xFF\\x01z é");
  EXPECT_EQ(quote_bytes(std::string(100, 'x'), 4), "xxxx...");
  std::string nul("a\0b", 3);
  EXPECT_EQ(quote_bytes(nul), "a\\x00b");
  // nlohmann's dump() throws type_error 316 on this; ours must not.
  json j{{"error", "bad \xff\xfe bytes"}};
  EXPECT_THROW((void)j.dump(), json::type_error);
  std::string text = safe_dump(j);
  EXPECT_TRUE(json::accept(text)) << text;
  EXPECT_EQ(error_reply(400, "x\xff").status, 400);
}

TEST_F(HttpApiTest, InvalidUtf8AnywhereGets400WithParsableJsonAndTheServerGoesOn) {
  start();
  const std::string cases[] = {
      "GET /api/v1/tasks?state=%FF HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",
      "GET /api/v1/tasks?%FE%FF=1 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",
      "GET /api/v1/%FFtasks HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",
      "GET /nope%C0%AF HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",
      "GET /api/v1/status HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Name: \xff\xfe\r\n\r\n",
      "GET /a%00b HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n",
  };
  for (const auto& request : cases) {
    std::string r = exchange(request);
    EXPECT_EQ(status_of(r), 400) << quote_bytes(request) << "\n" << quote_bytes(r);
    json body = parsed_body(r);
    ASSERT_FALSE(body.is_discarded()) << quote_bytes(r);
    EXPECT_TRUE(body["error"].is_string());
    EXPECT_TRUE(healthy()) << quote_bytes(request);
  }
  std::string r = post_task("{\"zone\": 2, \"note\": \"\xff\"}");
  EXPECT_EQ(status_of(r), 400) << quote_bytes(r);
  EXPECT_THAT(body_of(r), HasSubstr("UTF-8"));
  EXPECT_EQ(submitted(), 0u);
  // The message quotes the bytes escaped: the client can see what was wrong.
  EXPECT_THAT(parsed_body(exchange(cases[0]))["error"].get<std::string>(), HasSubstr("\\xFF"));
}

TEST_F(HttpApiTest, LimitsHoldBeforeTheBodyIsRead) {
  start();
  auto t0 = std::chrono::steady_clock::now();
  // 1 TB announced, nothing sent: read, it would wait for the read timeout (10 s).
  std::string huge = exchange(
      "POST /api/v1/tasks HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer secret-token\r\n"
      "Content-Length: 1000000000000\r\n\r\n",
      3s);
  EXPECT_EQ(status_of(huge), 413) << huge;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  EXPECT_EQ(status_of(post_task("{}", "Content-Length: 2\r\n")), 400);
  EXPECT_EQ(status_of(exchange("POST /api/v1/tasks HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                               "Authorization: Bearer secret-token\r\n"
                               "Content-Length: -5\r\n\r\n")),
            400);
  EXPECT_EQ(status_of(exchange("POST /api/v1/tasks HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                               "Authorization: Bearer secret-token\r\n"
                               "Transfer-Encoding: chunked\r\n\r\n"
                               "FFFFFFFFFFFF\r\n")),
            411);
  EXPECT_EQ(status_of(post_task("\x1f\x8b\x08", "Content-Encoding: gzip\r\n")), 415);
  // No length: httplib would read until the client closes.
  EXPECT_EQ(status_of(exchange("POST /api/v1/tasks HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                               "Authorization: Bearer secret-token\r\n\r\n" +
                                   std::string(100'000, '['),
                               3s)),
            411);
  std::string many;
  for (int i = 0; i < 100; ++i)
    many += "X-H" + std::to_string(i) + ": v\r\n";
  EXPECT_EQ(status_of(get("/api/v1/status", many)), 431);
  std::string big;
  for (int i = 0; i < 4; ++i)
    big += "X-Big" + std::to_string(i) + ": " + std::string(5000, 'b') + "\r\n";
  EXPECT_EQ(status_of(get("/api/v1/status", big)), 431);
  EXPECT_EQ(status_of(get("/api/v1/tasks/" + std::string(4000, '1'))), 414);
  EXPECT_EQ(submitted(), 0u);
  // Within the limits all is well.
  EXPECT_EQ(status_of(post_task(R"({"zone": 2})")), 201);
  EXPECT_EQ(submitted(), 1u);
}

TEST_F(HttpApiTest, AHandlerThatThrowsGets500AndTheNextRequestIsServed) {
  start();
  const uint64_t caught = caught_counts()["api"];
  intake_.throw_next = true;
  std::string r = post_task(R"({"zone": 2})");
  EXPECT_EQ(status_of(r), 500) << r;
  EXPECT_THAT(body_of(r), HasSubstr("internal error"));
  EXPECT_EQ(status_of(post_task(R"({"zone": 2})")), 201);
  EXPECT_TRUE(healthy());
  // Counted for /metrics and the status: one job of the API threw.
  EXPECT_EQ(caught_counts()["api"], caught + 1);
}

TEST_F(HttpApiTest, AChangeThatTimedOutWaitingForTheLoopIsNeverApplied) {
  start({}, Duration(300));
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  executor_.post([released] { released.wait(); });  // the loop is busy
  std::string r = post_task(R"({"zone": 2})");
  EXPECT_EQ(status_of(r), 503) << r;
  EXPECT_THAT(body_of(r), HasSubstr("nothing was done"));
  release.set_value();
  // Everything posted before this marker has run (or been skipped) once it runs.
  std::promise<void> drained;
  executor_.post([&] { drained.set_value(); });
  ASSERT_EQ(drained.get_future().wait_for(5s), std::future_status::ready);
  EXPECT_EQ(submitted(), 0u) << "the loop applied a change its client was told failed";
  // The same request on an idle loop is applied: the test can tell the two apart.
  EXPECT_EQ(status_of(post_task(R"({"zone": 2})")), 201);
  EXPECT_EQ(submitted(), 1u);
}

TEST_F(HttpApiTest, EventStreamsAreCappedAndLeaveThreadsForTheApi) {
  ApiSettings s;
  s.max_event_streams = 2;
  start(s);
  const std::string sse = "GET /api/v1/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  RawConnection a(port_), b(port_);
  ASSERT_TRUE(a.send(sse) && b.send(sse));
  EXPECT_THAT(a.read(2s, "event stream"), HasSubstr("200 OK"));
  EXPECT_THAT(b.read(2s, "event stream"), HasSubstr("200 OK"));
  std::string third = exchange(sse);
  EXPECT_EQ(status_of(third), 503) << third;
  EXPECT_THAT(third, HasSubstr("Retry-After"));
  // Many plain requests at once still get through while both streams hold their threads.
  std::vector<std::future<int>> gets;
  for (int i = 0; i < 20; ++i)
    gets.push_back(
        std::async(std::launch::async, [&] { return status_of(get("/api/v1/status")); }));
  for (auto& g : gets)
    EXPECT_EQ(g.get(), 200);
}

TEST_F(HttpApiTest, ApiAnswersCarryNosniffAndARestrictivePolicy) {
  start();
  for (const char* target : {"/api/v1/status", "/nope", "/api/v1/tasks?limit=0"}) {
    std::string r = get(target);
    EXPECT_THAT(r, HasSubstr("X-Content-Type-Options: nosniff")) << target;
    EXPECT_THAT(r, HasSubstr("Content-Security-Policy: default-src 'none'; frame-ancestors 'none'"))
        << target;
  }
}

TEST_F(HttpApiTest, MapIsRenderedOnceAndAgainOnlyForAnotherMap) {
  start();
  std::string first = body_of(get("/api/v1/map"));
  EXPECT_EQ(json::parse(first)["rows"][3], "EEEE");
  EXPECT_EQ(body_of(get("/api/v1/map")), first);
  std::promise<void> swapped;
  executor_.post([&] {
    info_.map = small_map(CellKind::Obstacle);
    swapped.set_value();
  });
  swapped.get_future().wait();
  EXPECT_EQ(json::parse(body_of(get("/api/v1/map")))["rows"][3], "EEEO");
}

TEST_F(HttpApiTest, ForeignHostHeadersAreRefused) {
  ApiSettings s;
  s.allowed_hosts = {"robots.factory.lan"};
  start(s);
  std::string evil = get_with_host("rebind.attacker.example");
  EXPECT_EQ(status_of(evil), 421) << evil;
  EXPECT_THAT(body_of(evil), HasSubstr("allowed_hosts"));
  for (const char* ok : {"127.0.0.1", "localhost:8377", "LOCALHOST", "[::1]:8377",
                         "robots.factory.lan:8377", "192.168.1.20:8377"}) {
    EXPECT_EQ(status_of(get_with_host(ok)), 200) << ok;
  }
  EXPECT_EQ(status_of(exchange("GET /healthz HTTP/1.1\r\nHost: a\r\nHost: b\r\n\r\n")), 400);
}

TEST_F(HttpApiTest, ListeningOffLoopbackNeedsAllowRemote) {
  ApiSettings s;
  s.listen = {Endpoint::tcp("0.0.0.0", 0)};
  HttpApi refused(executor_, controller_, hub_, metrics_, "t");
  auto r = refused.start(s);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.error().message, HasSubstr("allow_remote"));
  s.allow_remote = true;
  HttpApi allowed(executor_, controller_, hub_, metrics_, "t");
  auto ok = allowed.start(s);
  EXPECT_TRUE(ok) << ok.error().message;
  allowed.stop();
}

}  // namespace
