// Open-loop load on robocleand's control API: RATE requests per second for SECONDS, spread over
// four client threads, each request sent at its scheduled time (so a slow reply does not lower
// the offered rate). Mix: 45% GET /api/v1/tasks, 45% GET /api/v1/status, 10% POST a task.
// Prints the latency p50, p90, p99 and max in milliseconds.
//   api_load HOST PORT TOKEN_FILE [RATE=200] [SECONDS=10] [POST_EVERY=10 (0: no POSTs)]
#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: api_load HOST PORT TOKEN_FILE [RATE] [SECONDS]\n");
    return 2;
  }
  std::string host = argv[1];
  int port = std::stoi(argv[2]);
  std::string token;
  std::ifstream(argv[3]) >> token;
  double rate = argc > 4 ? std::stod(argv[4]) : 200.0;
  double seconds = argc > 5 ? std::stod(argv[5]) : 10.0;
  size_t post_every = argc > 6 ? size_t(std::stoul(argv[6])) : 10;
  constexpr int kThreads = 4;
  size_t total = size_t(rate * seconds);
  std::vector<double> latencies;
  std::mutex mutex;
  int errors = 0;
  auto start = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      httplib::Client c(host, port);
      c.set_keep_alive(true);
      c.set_tcp_nodelay(true);
      httplib::Headers auth = {{"Authorization", "Bearer " + token}};
      for (size_t i = size_t(t); i < total; i += kThreads) {
        auto when = start + std::chrono::microseconds(int64_t(double(i) * 1e6 / rate));
        std::this_thread::sleep_until(when);
        httplib::Result r =
            (i % 10 == 0)  ? c.Post("/api/v1/tasks", auth, R"({"zone": 1})", "application/json")
            : (i % 2 == 0) ? c.Get("/api/v1/tasks?limit=50")
                           : c.Get("/api/v1/status");
        // Latency from the scheduled send time: includes any queueing behind earlier requests.
        double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - when)
                .count();
        std::lock_guard lock(mutex);
        latencies.push_back(ms);
        if (!r || r->status >= 300) ++errors;
      }
    });
  }
  for (auto& th : threads)
    th.join();
  std::sort(latencies.begin(), latencies.end());
  auto pct = [&](double p) { return latencies[size_t(p * double(latencies.size() - 1))]; };
  std::printf("api_load: %zu requests at %.0f/s for %.0f s (POST every %zu), %d errors\n",
              latencies.size(), rate, seconds, post_every, errors);
  std::printf("latency ms: p50 %.2f  p90 %.2f  p99 %.2f  max %.2f\n", pct(0.5), pct(0.9), pct(0.99),
              latencies.back());
  return errors == 0 ? 0 : 1;
}
