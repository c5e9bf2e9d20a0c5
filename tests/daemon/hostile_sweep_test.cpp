// The hostile sweep: a few hundred malformed, oversized and malicious raw HTTP requests against
// the real robocleand on the simulator. Afterwards the daemon must be alive, /healthz must answer
// and a task added before the sweep must still be there. A request after which /healthz no
// longer answers counts as a crash; the daemon is then restarted so the sweep can go on, which
// lets the same test measure an older binary (ROBOCLEAN_SWEEP_REPORT=1 prints, never fails).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "tests/support/daemon_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/raw_http.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace roboclean::testing;
using namespace std::string_literals;
using namespace std::chrono_literals;

struct Probe {
  std::string kind;
  std::string bytes;
  bool slow = false;  // sent without half-closing: the server must time it out on its own
};

const char* const kTargets[] = {"/api/v1/status", "/api/v1/tasks",  "/api/v1/tasks/1",
                                "/api/v1/zones",  "/api/v1/robots", "/api/v1/alerts",
                                "/api/v1/map",    "/metrics",       "/nope"};
const char* const kBadBytes[] = {"%FF", "%C0%AF", "%ED%A0%80", "%F4%90%80%80", "%E2%82",
                                 "%80", "%FE%FF", "%00",       "\xff",         "\xc3\x28"};

std::string request(const std::string& method, const std::string& target,
                    const std::string& headers = "", const std::string& body = "") {
  return method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + headers + "\r\n" + body;
}

std::string with_body(const std::string& method, const std::string& target,
                      const std::string& token, const std::string& body,
                      const std::string& extra = "") {
  return request(method, target,
                 "Authorization: Bearer " + token + "\r\nContent-Type: application/json\r\n" +
                     "Content-Length: " + std::to_string(body.size()) + "\r\n" + extra,
                 body);
}

std::vector<Probe> hostile_requests(const std::string& token) {
  std::vector<Probe> out;
  auto add = [&](std::string kind, std::string bytes, bool slow = false) {
    out.push_back({std::move(kind), std::move(bytes), slow});
  };
  for (const char* t : kTargets) {
    for (const char* b : kBadBytes) {
      std::string bad = b;
      add("utf8-path", request("GET", std::string(t) + bad));
      add("utf8-query-value", request("GET", std::string(t) + "?state=" + bad + "&limit=1"));
      add("utf8-query-key", request("GET", std::string(t) + "?" + bad + "=1"));
    }
  }
  for (const char* b : kBadBytes) {
    std::string raw = b[0] == '%' ? "\xff\xfe" : b;
    add("utf8-header", request("GET", "/api/v1/status", "X-Evil: " + raw + "\r\n"));
    add("utf8-header-name", request("GET", "/api/v1/status", "X-" + raw + ": 1\r\n"));
    add("utf8-host", "GET /api/v1/status HTTP/1.1\r\nHost: " + raw + "\r\n\r\n");
    add("utf8-body",
        with_body("POST", "/api/v1/tasks", token, "{\"zone\": 2, \"note\": \"" + raw + "\"}"));
    add("utf8-body-key", with_body("POST", "/api/v1/zones", token, "{\"" + raw + "\": 1}"));
    add("utf8-speech",
        with_body("POST", "/api/v1/speech", token, "{\"phrase\": \"clean " + raw + "\"}"));
    add("utf8-auth", request("POST", "/api/v1/tasks",
                             "Authorization: Bearer " + raw + "\r\nContent-Length: 2\r\n", "{}"));
  }
  // Sizes.
  add("huge-header-line",
      request("GET", "/api/v1/status", "X-A: " + std::string(9000, 'a') + "\r\n"));
  std::string many;
  for (int i = 0; i < 500; ++i)
    many += "X-" + std::to_string(i) + ": v\r\n";
  add("500-headers", request("GET", "/api/v1/status", many));
  std::string big;
  for (int i = 0; i < 10; ++i)
    big += "X-B" + std::to_string(i) + ": " + std::string(8000, 'b') + "\r\n";
  add("80k-headers", request("GET", "/api/v1/status", big));
  add("huge-uri", request("GET", "/api/v1/tasks?x=" + std::string(20000, 'x')));
  add("long-path", request("GET", "/api/v1/tasks/" + std::string(7000, '9')));
  add("long-id", request("GET", "/api/v1/tasks/99999999999999999999999999"));
  add("negative-id", request("DELETE", "/api/v1/tasks/-9223372036854775809",
                             "Authorization: Bearer " + token + "\r\n"));
  for (const char* cl : {"1000000000000", "18446744073709551616", "-1", "abc", "1e9", " 5",
                         "99999999999999999999999999999", "5, 5", "0x10"}) {
    add("content-length",
        request("POST", "/api/v1/tasks",
                "Authorization: Bearer " + token + "\r\nContent-Length: " + cl + "\r\n",
                "[1,2]"));  // 5 bytes: " 5" is a length httplib takes
  }
  add("post-no-length", request("POST", "/api/v1/tasks", "Authorization: Bearer " + token + "\r\n",
                                std::string(200'000, '{')));
  add("two-lengths",
      request("POST", "/api/v1/tasks", "Content-Length: 2\r\nContent-Length: 200\r\n", "{}"));
  // Framing and encodings.
  for (const char* chunk : {"FFFFFFFFFFFFFFFF\r\n", "zz\r\nab\r\n0\r\n\r\n", "-1\r\n",
                            "5\r\n{\"zo\r\n0\r\n\r\n", "100000000\r\nxx"}) {
    add("bad-chunked",
        request("POST", "/api/v1/tasks",
                "Authorization: Bearer " + token + "\r\nTransfer-Encoding: chunked\r\n", chunk));
  }
  add("te-and-cl", request("POST", "/api/v1/tasks",
                           "Transfer-Encoding: chunked\r\nContent-Length: 3\r\n", "0\r\n\r\n"));
  for (const char* enc : {"gzip", "br", "deflate", "gzip, gzip", "identity, gzip", "x-evil"}) {
    add("content-encoding", with_body("POST", "/api/v1/tasks", token, "\x1f\x8b\x08\x00garbage",
                                      std::string("Content-Encoding: ") + enc + "\r\n"));
  }
  // Hosts (DNS rebinding) and methods.
  for (const char* host : {"attacker.example", "attacker.example:8377", "[::1", "127.0.0.1.evil",
                           "", "localhost.attacker.example", "a:b:c"}) {
    add("wrong-host", std::string("GET /api/v1/status HTTP/1.1\r\nHost: ") + host + "\r\n\r\n");
  }
  for (const std::string& m : {"FOO"s, "PUT"s, "PATCH"s, "OPTIONS"s, "TRACE"s, "CONNECT"s, "HEAD"s,
                               "PRI"s, "get"s, "G\0T"s, "GET\xff"s, "DELETE"s}) {
    add("method", request(m, "/api/v1/status"));
  }
  // NUL bytes and broken request lines.
  add("nul-path", "GET /api/v1/\0status HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"s);
  add("nul-header", "GET /api/v1/status HTTP/1.1\r\nHost: 127.0.0.1\r\nX: a\0b\r\n\r\n"s);
  add("nul-body", with_body("POST", "/api/v1/tasks", token, "{\"zone\": 2\0}"s));
  for (const char* line :
       {"GET\r\n\r\n", "GET / HTTP/9.9\r\n\r\n", "GET  HTTP/1.1\r\n\r\n", "\r\n\r\n\r\n",
        "GET http://evil/ HTTP/1.1\r\nHost: evil\r\n\r\n", "GET /api/v1/status HTTP/1.0\r\n\r\n",
        " / HTTP/1.1\r\n\r\n", "GET /api/v1/status HTTP/1.1\nHost: 127.0.0.1\n\n",
        "GET /api/v1/status HTTP/1.1\r\nHost 127.0.0.1\r\n\r\n"}) {
    add("request-line", line);
  }
  // Bodies: nesting, numbers, types.
  add("deep-array",
      with_body("POST", "/api/v1/tasks", token, std::string(30000, '[') + std::string(30000, ']')));
  add("deep-object", with_body("POST", "/api/v1/zones", token, [] {
        std::string s;
        for (int i = 0; i < 5000; ++i)
          s += "{\"a\":";
        return s + "1" + std::string(5000, '}');
      }()));
  add("deep-unclosed", with_body("POST", "/api/v1/speech", token, std::string(60000, '[')));
  for (const char* body : {R"({"zone": 99999999999999999999999999})",
                           R"({"zone": 18446744073709551616})",
                           R"({"zone": -9223372036854775809})",
                           R"({"zone": 2, "priority": 1e400})",
                           R"({"zone": 2, "priority": 18446744073709551615})",
                           R"({"zone": 2, "priority": -1})",
                           R"({"zone": 2, "within": "99999999999999999999h"})",
                           R"({"zone": 2, "within": "-5m"})",
                           R"({"zone": 2, "deadline": "9999-99-99T99:99:99Z"})",
                           R"({"zone": 2, "deadline": "25:61"})",
                           R"({"zone": null})",
                           R"({"zone": [2]})",
                           R"({"zone": {"id": 2}})",
                           R"([])",
                           R"("x")",
                           R"(null)",
                           R"({"zone": 2, "note": 5})",
                           R"({"zone": 2,)",
                           R"({"zone": 2}{"zone": 3})",
                           R"({"zone": "\ud800"})",
                           R"({"zone": "\u0000"})"}) {
    add("task-body", with_body("POST", "/api/v1/tasks", token, body));
  }
  for (const char* body :
       {R"({"id": 9223372036854775808, "rect": [0,0,1,1]})",
        R"({"id": 900, "rect": [0, 0, 4294967296, 1]})",
        R"({"id": 901, "rect": [-9223372036854775808, 0, 1, 1]})",
        R"({"id": 902, "rect": [0, 0, 1e300, 1]})", R"({"id": 903, "rect": [1, 2, 3]})",
        R"({"id": 904, "name": 7, "rect": [0,0,1,1]})", R"({"id": 905, "aliases": "x"})",
        R"({"id": -1})"}) {
    add("zone-body", with_body("POST", "/api/v1/zones", token, body));
  }
  for (const char* t : {"/api/v1/tasks?limit=99999999999999999999", "/api/v1/tasks?limit=-1",
                        "/api/v1/tasks?zone=1e5", "/api/v1/tasks?robot=18446744073709551616",
                        "/api/v1/alerts?open=%00", "/api/v1/tasks?state=&state=&state=",
                        "/api/v1/auctions?limit=0x10", "/api/v1/tasks?%=%", "/%2e%2e/%2e%2e/etc"}) {
    add("query", request("GET", t));
  }
  // Ranges on API answers.
  for (const char* range : {"bytes=0-0,1-1,2-2,3-3,4-4,5-5,6-6,7-7,8-8,9-9", "bytes=-99999999999",
                            "bytes=99999999999-", "bytes=5-1", "bytes=a-b"}) {
    add("range", request("GET", "/api/v1/map", std::string("Range: ") + range + "\r\n"));
  }
  // Random garbage, seeded.
  std::mt19937 rng(11);
  for (int i = 0; i < 40; ++i) {
    std::string junk(size_t(1 + rng() % 300), '\0');
    for (auto& c : junk)
      c = char(rng() % 256);
    // Ended as a request would be, so the server must answer or close at once.
    add("garbage", i % 2 == 0 ? junk + "\r\n\r\n" : "GET /api/v1/" + junk + " HTTP/1.1\r\n\r\n");
  }
  add("garbage-unended", "\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", true);  // a TLS hello
  // Slowloris: the request never ends; the probe gives up after a short wait.
  add("slowloris", "GET /api/v1/status HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ", true);
  add("slowloris-body",
      request("POST", "/api/v1/tasks",
              "Authorization: Bearer " + token + "\r\nContent-Length: 500\r\n", "{\"zone\""),
      true);
  return out;
}

class HostileSweep : public ::testing::Test {
 protected:
  std::string config_text() const {
    const std::string src = ROBOCLEAN_SOURCE_DIR;
    return "config_version = 1\n[backend.simulator]\nmap = \"" + src +
           "/config/factory.map\"\nstep_period = \"20ms\"\n[factory]\nzones_file = \"" + src +
           "/config/factory.zones.toml\"\n[fleet]\npoll_interval = \"200ms\"\n"
           "[api]\nlisten = [\"127.0.0.1:0\"]\nsocket = \"" +
           (dir_ / "api.sock") + "\"\n[paths]\nstate_dir = \"" + (dir_ / "state") + "\"\n";
  }
  // Starts robocleand and returns its TCP port (0 on failure).
  uint16_t start() {
    daemon_ = std::make_unique<DaemonProcess>(config_, dir_.path());
    std::string ready = daemon_->start_ready();
    auto at = ready.find("X_ROBOCLEAN_API=http://127.0.0.1:");
    if (at == std::string::npos) return 0;
    return uint16_t(std::stoi(ready.substr(at + 33)));
  }
  std::string token() const {
    std::ifstream in(dir_ / "state/api-token");
    std::string t;
    in >> t;
    return t;
  }
  bool healthy(uint16_t port) {
    return status_of(raw_exchange(port, "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", 3s)) ==
           200;
  }

  TempDir dir_;
  std::string config_ = dir_.write("roboclean.toml", config_text());
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(HostileSweep, HundredsOfHostileRequestsLeaveTheDaemonServingAndTheTaskThere) {
  const bool report_only = std::getenv("ROBOCLEAN_SWEEP_REPORT") != nullptr;
  uint16_t port = start();
  ASSERT_NE(port, 0) << daemon_->output();
  auto added =
      unix_client(dir_ / "api.sock")
          ->Post("/api/v1/tasks", {{"Authorization", "Bearer " + token()}},
                 R"({"zone": 2, "within": "8h", "note": "before the sweep"})", "application/json");
  ASSERT_TRUE(added && added->status == 201) << (added ? added->body : "no answer");
  const int64_t task = json::parse(added->body)["id"];

  auto probes = hostile_requests(token());
  int crashes = 0;
  std::map<std::string, int> crashes_by_kind;
  std::map<int, int> statuses;
  auto t0 = std::chrono::steady_clock::now();
  for (const auto& p : probes) {
    if (p.slow) {
      // Held open while other requests are served, then dropped.
      RawConnection held(port);
      held.send(p.bytes);
      EXPECT_TRUE(healthy(port)) << p.kind << ": a stalled request blocks the API";
      held.read(300ms);
    } else {
      auto s0 = std::chrono::steady_clock::now();
      int status = status_of(raw_exchange(port, p.bytes, 2s));
      statuses[status]++;
      if (std::getenv("ROBOCLEAN_SWEEP_VERBOSE") != nullptr) {
        std::cout << p.kind << " -> " << status << " in "
                  << std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count()
                  << " s\n";
      }
    }
    if (!healthy(port)) {
      ++crashes;
      ++crashes_by_kind[p.kind];
      daemon_->kill(SIGKILL);
      port = start();
      ASSERT_NE(port, 0) << "after " << p.kind << ":\n" << daemon_->output();
    }
  }
  // Beyond the cap of event streams, and a slowloris crowd: the API still answers.
  {
    std::vector<std::unique_ptr<RawConnection>> crowd;
    for (int i = 0; i < 40; ++i) {
      crowd.push_back(std::make_unique<RawConnection>(port));
      crowd.back()->send(i % 2 == 0 ? "GET /api/v1/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"
                                    : "GET /api/v1/status HTTP/1.1\r\nHost: 1");
    }
    EXPECT_TRUE(report_only || healthy(port)) << "40 held connections starve the API";
  }
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "hostile sweep: " << probes.size() + 40 << " requests (" << probes.size()
            << " probes + 40 held connections) in " << secs << " s, " << crashes << " crashes\n";
  for (const auto& [kind, n] : crashes_by_kind)
    std::cout << "  crashed by " << kind << ": " << n << "\n";
  for (const auto& [status, n] : statuses)
    std::cout << "  status " << status << ": " << n << "\n";
  if (report_only) return;

  EXPECT_GE(probes.size(), 300u);
  EXPECT_EQ(crashes, 0);
  EXPECT_TRUE(healthy(port));
  EXPECT_EQ(statuses[500], 0) << "a hostile request reached a handler that threw";
  auto after = unix_client(dir_ / "api.sock")->Get("/api/v1/tasks/" + std::to_string(task));
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200) << after->body;
  EXPECT_THAT(after->body, HasSubstr("before the sweep"));
  EXPECT_THAT(daemon_->output(), Not(HasSubstr(token())));
}

}  // namespace
