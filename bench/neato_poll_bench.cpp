// neato_poll_bench: NeatoBackend polling 100 robots once a second against `roboclean sim serve`
// over loopback TLS. Reports the client's CPU (% of one core), resident memory, and TLS
// handshakes against connections and polls: all of them, and those after a first round of
// polls has opened each robot's connection (the steady state). Not run by ctest (it takes a
// minute).
// usage: neato_poll_bench [--robots N] [--seconds S] [--roboclean PATH] [--fresh-connections]
// --fresh-connections: the server closes each connection once its reply is sent (as servers
// that drop idle connections do), so every poll pays a TCP connect and a TLS handshake.
#include <curl/curl.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "base/real_executor.hpp"
#include "neato_client/neato_backend.hpp"

using namespace roboclean;
using namespace std::chrono;

namespace {

double cpu_seconds() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}

long status_kb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::stol(line.substr(std::strlen(key)));
  return -1;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int main(int argc, char** argv) {
  int robots = 100, seconds = 60;
  std::string roboclean = ROBOCLEAN_BINARY_DIR "/daemon/roboclean";
  bool fresh = false;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has_value = i + 1 < argc;
    if (k == "--fresh-connections")
      fresh = true;
    else if (has_value && k == "--robots")
      robots = std::atoi(argv[++i]);
    else if (has_value && k == "--seconds")
      seconds = std::atoi(argv[++i]);
    else if (has_value && k == "--roboclean")
      roboclean = argv[++i];
  }
  const auto dir =
      std::filesystem::temp_directory_path() / ("neato-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string map = (dir / "fleet.map").string(), creds = (dir / "creds.json").string();
  {
    std::ofstream m(map);
    m << robots << " 10 " << robots << " 1000\n" << std::string(size_t(robots), 'B') << "\n";
    for (int y = 1; y < 10; ++y)
      m << std::string(size_t(robots), 'E') << "\n";
  }
  const std::string cmd = roboclean + " sim serve --map " + map + " --port 0 --admin" +
                          (fresh ? " --keep-alive 0" : "") + " --credentials-out " + creds + " > " +
                          (dir / "server.log").string() + " 2>&1 & echo $!";
  FILE* p = popen(cmd.c_str(), "r");
  long server_pid = 0;
  if (p == nullptr || std::fscanf(p, "%ld", &server_pid) != 1) return 1;
  pclose(p);
  nlohmann::json c;
  for (int i = 0; i < 100 && !c.is_object(); ++i) {
    std::this_thread::sleep_for(milliseconds(50));
    c = nlohmann::json::parse(read_file(creds), nullptr, false);
  }
  if (!c.is_object()) {
    std::cerr << "sim serve did not start\n";
    return 1;
  }
  std::ofstream(dir / "ca.pem") << c["ca_pem"].get<std::string>();

  curl_global_init(CURL_GLOBAL_DEFAULT);
  neato::NeatoBackendConfig config;
  config.beehive_url = c["beehive_url"];
  config.auth = neato::AuthMode::Token;
  config.token = c["token"];
  config.ca_file = (dir / "ca.pem").string();
  config.worker_threads = 8;
  neato::CurlTransport admin(neato::curl_options(config));
  auto server_stats = [&] {
    auto r = admin.perform({"GET",
                            config.beehive_url + "_sim/stats",
                            {{"Authorization", "Bearer " + c["admin_token"].get<std::string>()}},
                            "",
                            "admin"});
    return r ? nlohmann::json::parse(r->body, nullptr, false) : nlohmann::json();
  };
  RealExecutor agents;
  agents.start_thread();
  std::atomic<int64_t> ok = 0, failed = 0;
  long rss_before = 0;
  double cpu0 = 0;
  steady_clock::time_point t0;
  neato::TransportStats stats;
  nlohmann::json warm;  // the server's counts once every robot has been polled once
  {
    neato::NeatoBackend backend(agents, config);
    std::atomic<bool> listed = false;
    backend.discover([&](auto r) { listed = bool(r); });
    while (!listed)
      std::this_thread::sleep_for(milliseconds(10));
    std::atomic<int> first_round = 0;
    for (int r = 1; r <= robots; ++r)
      backend.query_status(RobotId(r), [&](Result<RobotStatus>) { ++first_round; });
    while (first_round < robots)
      std::this_thread::sleep_for(milliseconds(10));
    warm = server_stats();
    rss_before = status_kb("VmRSS:");
    cpu0 = cpu_seconds();
    t0 = steady_clock::now();
    for (int s = 0; s < seconds; ++s) {
      for (int r = 1; r <= robots; ++r)
        backend.query_status(RobotId(r), [&](Result<RobotStatus> st) { (st ? ok : failed)++; });
      std::this_thread::sleep_until(t0 + std::chrono::seconds(s + 1));
    }
    while (ok + failed < int64_t(robots) * seconds &&
           steady_clock::now() < t0 + std::chrono::seconds(seconds + 10))
      std::this_thread::sleep_for(milliseconds(10));
    stats = backend.transport_stats();
  }
  const double wall = duration<double>(steady_clock::now() - t0).count();
  const double cpu = cpu_seconds() - cpu0;
  const long rss = status_kb("VmRSS:"), hwm = status_kb("VmHWM:");
  agents.stop();

  const nlohmann::json ss = server_stats();
  curl_global_cleanup();
  ::kill(pid_t(server_pid), SIGTERM);

  std::printf("neato_poll_bench: %d robots x %d s, %.1f s wall\n", robots, seconds, wall);
  std::printf("  polls ok %lld, failed %lld\n", (long long)ok.load(), (long long)failed.load());
  std::printf("  client CPU %.2f s = %.2f %% of one core, %.3f ms per poll\n", cpu,
              100.0 * cpu / wall, 1000.0 * cpu / double(std::max<int64_t>(1, ok + failed)));
  std::printf("  client RSS %ld KiB at start of polling, %ld KiB at end, peak %ld KiB\n",
              rss_before, rss, hwm);
  std::printf("  client requests %llu, new connections %llu\n", (unsigned long long)stats.requests,
              (unsigned long long)stats.connections);
  if (ss.is_object())
    std::printf("  server TLS handshakes %llu (incl. this stats request), requests %llu\n",
                (unsigned long long)ss["handshakes"].get<uint64_t>(),
                (unsigned long long)ss["requests"].get<uint64_t>());
  std::printf("  handshakes per poll %.4f\n",
              ss.is_object() ? double(ss["handshakes"].get<uint64_t>()) / double(ok + failed) : -1);
  // The admin channel keeps its connection, so the second stats request adds no handshake.
  if (ss.is_object() && warm.is_object())
    std::printf("  handshakes after the first round of polls %llu (steady state)\n",
                (unsigned long long)(ss["handshakes"].get<uint64_t>() -
                                     warm["handshakes"].get<uint64_t>()));
  std::filesystem::remove_all(dir);
  return failed == 0 ? 0 : 1;
}
