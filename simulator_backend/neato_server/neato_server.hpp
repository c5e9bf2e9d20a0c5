// A Neato-compatible cloud in front of the simulator: Beehive login, robot list and persistent
// maps; Nucleo messages signed and checked as the cloud does; zone cleaning through boundaries
// made from the zones; fault injection for tests. Independent of neato_client by design.
#pragma once

#include <atomic>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "agents/zone.hpp"
#include "base/executor.hpp"
#include "simulator_backend/neato_server/https_server.hpp"
#include "simulator_backend/neato_server/tls_certs.hpp"
#include "simulator_backend/on_loop.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace roboclean::sim {

// Faults drawn at random for a share of all requests (Beehive and Nucleo), reproducible by seed.
struct RandomFaults {
  double rate = 0;  // 0..1: the share of requests that go wrong
  uint64_t seed = 1;
  int32_t hang_ms = 35'000;  // past the client's timeout (30 s by default)
};

struct NeatoServerOptions {
  HttpsOptions https;
  std::string vendor = "neato";
  std::string map_id = "2024-01-01T00:00:00Z";
  uint64_t seed = 0;   // 0 = fresh random serials and keys
  bool admin = false;  // /_sim/ endpoints for fault injection (need the admin token)
  RandomFaults faults;
};

// What the random faults did, by kind.
struct FaultCounts {
  uint64_t status_5xx = 0;    // 500/502/503/504, not run (503 sometimes with Retry-After)
  uint64_t rate_limited = 0;  // 429 with Retry-After (seconds, an HTTP-date or a huge number)
  uint64_t hangs = 0;         // run, then the reply waits past the client's timeout
  uint64_t drops_before = 0;  // connection closed mid-reply, command not run
  uint64_t drops_after = 0;   // command run, then the connection closed mid-reply
  uint64_t malformed = 0;     // run, then truncated JSON, wrong types or "name": null
  uint64_t total() const {
    return status_5xx + rate_limited + hangs + drops_before + drops_after + malformed;
  }
};

struct SimRobotCredentials {
  RobotId id = 0;
  std::string serial;
  std::string secret_key;
};

struct Fault {
  enum class Kind { Delay, Status, Drop, Malformed };
  Kind kind = Kind::Status;
  std::string serial;  // empty = any Nucleo robot; "beehive" = Beehive requests
  int32_t count = 1;   // how many requests it hits
  int32_t delay_ms = 0;
  int32_t status = 503;
};

class NeatoServer {
 public:
  // @p backend must tick on @p executor; both outlive the server.
  static Result<std::unique_ptr<NeatoServer>> create(Executor& executor, SimulatorBackend& backend,
                                                     std::vector<Zone> zones,
                                                     const TlsMaterial& tls,
                                                     NeatoServerOptions options = {});
  ~NeatoServer();

  Result<int> start();
  void stop();
  std::string base_url() const { return https_->base_url(); }
  const std::vector<SimRobotCredentials>& robots() const { return robots_; }
  const std::string& email() const { return email_; }
  const std::string& password() const { return password_; }
  const std::string& token() const { return token_; }  // a pre-issued OAuth2-style token
  const std::string& admin_token() const { return admin_token_; }
  // Everything a client needs, as JSON (secrets included: write it to a 0600 file).
  nlohmann::json credentials() const;

  void inject(Fault fault);
  uint64_t handshakes() const { return https_->handshakes(); }
  uint64_t requests() const { return requests_.load(); }
  FaultCounts fault_counts() const;
  // How often @p cmd was carried out on robot @p id (the world accepted it).
  uint64_t applied(RobotId id, const std::string& cmd) const;

 private:
  struct Reply {
    int status = 200;
    nlohmann::json body;
  };
  NeatoServer(Executor& executor, SimulatorBackend& backend, std::vector<Zone> zones,
              NeatoServerOptions options);
  void routes();
  bool authorized(const httplib::Request& req);
  bool apply_fault(const std::string& target, httplib::Response& res);
  enum class RandomKind { None, Status, RateLimit, Hang, DropBefore, DropAfter, Malformed };
  RandomKind draw_fault();
  // Answers with the random fault that comes before the request is handled; true if it did.
  bool fault_before(RandomKind kind, httplib::Response& res);
  // Sends @p body (the handled request's reply) as the random fault after it says.
  void reply_after(RandomKind kind, int status, nlohmann::json body, httplib::Response& res);
  Reply nucleo(const httplib::Request& req, const std::string& vendor, const std::string& serial);
  Reply command(const SimRobotCredentials& robot, const nlohmann::json& msg);
  nlohmann::json state_json(RobotId id, const RobotStatus& s, const std::string& result);
  nlohmann::json boundaries(RobotId id);
  const Zone* zone_for_boundary(RobotId id, const std::string& boundary_id);
  void set_boundaries(RobotId id, const nlohmann::json& list);
  // The simulator lives on the executor's thread; HTTP threads wait for it there.
  template <class F>
  auto on_loop(F&& fn) -> decltype(fn()) {
    return run_on(executor_, std::forward<F>(fn));
  }

  Executor& executor_;
  SimulatorBackend& backend_;
  std::vector<Zone> zones_;
  NeatoServerOptions options_;
  std::unique_ptr<HttpsServer> https_;
  std::vector<SimRobotCredentials> robots_;
  std::string email_, password_, token_, admin_token_;

  mutable std::mutex mutex_;  // sessions, faults, boundaries, random faults, counts
  std::set<std::string> sessions_;
  std::vector<Fault> faults_;
  std::map<RobotId, std::vector<std::pair<nlohmann::json, Zone>>> boundaries_;
  ZoneId next_zone_id_ = 1'000'000;
  std::atomic<uint64_t> requests_{0};
  std::mt19937_64 fault_rng_;
  FaultCounts fault_counts_;
  std::map<std::pair<RobotId, std::string>, uint64_t> applied_;
};

// Cell rectangle of a polygon with vertices normalised to the map (x / width, y / height).
std::optional<Rect> rect_from_vertices(const nlohmann::json& vertices, const Grid& grid);

}  // namespace roboclean::sim
