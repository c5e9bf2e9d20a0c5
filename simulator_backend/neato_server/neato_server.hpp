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
#include <set>
#include <string>
#include <vector>

#include "agents/zone.hpp"
#include "base/executor.hpp"
#include "simulator_backend/neato_server/https_server.hpp"
#include "simulator_backend/neato_server/tls_certs.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace roboclean::sim {

struct NeatoServerOptions {
  HttpsOptions https;
  std::string vendor = "neato";
  std::string map_id = "2024-01-01T00:00:00Z";
  uint64_t seed = 0;   // 0 = fresh random serials and keys
  bool admin = false;  // /_sim/ endpoints for fault injection (need the admin token)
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
  Reply nucleo(const httplib::Request& req, const std::string& vendor, const std::string& serial);
  Reply command(const SimRobotCredentials& robot, const nlohmann::json& msg);
  nlohmann::json state_json(RobotId id, const RobotStatus& s, const std::string& result);
  nlohmann::json boundaries(RobotId id);
  const Zone* zone_for_boundary(RobotId id, const std::string& boundary_id);
  void set_boundaries(RobotId id, const nlohmann::json& list);
  // The simulator lives on the executor's thread; HTTP threads wait for it there.
  template <class F>
  auto on_loop(F&& fn) -> decltype(fn()) {
    auto task = std::make_shared<std::packaged_task<decltype(fn())()>>(std::forward<F>(fn));
    auto future = task->get_future();
    executor_.post([task] { (*task)(); });
    return future.get();
  }

  Executor& executor_;
  SimulatorBackend& backend_;
  std::vector<Zone> zones_;
  NeatoServerOptions options_;
  std::unique_ptr<HttpsServer> https_;
  std::vector<SimRobotCredentials> robots_;
  std::string email_, password_, token_, admin_token_;

  std::mutex mutex_;  // sessions, faults, boundaries
  std::set<std::string> sessions_;
  std::vector<Fault> faults_;
  std::map<RobotId, std::vector<std::pair<nlohmann::json, Zone>>> boundaries_;
  ZoneId next_zone_id_ = 1'000'000;
  std::atomic<uint64_t> requests_{0};
};

// Cell rectangle of a polygon with vertices normalised to the map (x / width, y / height).
std::optional<Rect> rect_from_vertices(const nlohmann::json& vertices, const Grid& grid);

}  // namespace roboclean::sim
