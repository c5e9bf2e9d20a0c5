// A Valetudo-compatible stand-in in front of the simulator: each simulated robot gets its own
// loopback HTTP server speaking Valetudo's REST API v2 shapes (robot info, capabilities, state
// attributes, the map's robot and charger entities, BasicControl, ZoneCleaning, Locate), in a
// frame of its own (cm, y down). Unlike the real mock robot, a zone clean does clean.
// Independent of valetudo_client by design: it is what that client is tested against.
#pragma once

#include <httplib.h>

#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "base/executor.hpp"
#include "simulator_backend/on_loop.hpp"
#include "simulator_backend/simulator_backend.hpp"

namespace roboclean::sim {

// Where a robot's own frame puts the grid: cm = origin + cm_per_cell * R(quarter_turns) * grid.
struct ValetudoFrame {
  double origin_x = 0;
  double origin_y = 0;
  double cm_per_cell = 50;
  int32_t quarter_turns = 0;  // 0..3: the grid turned clockwise by 90 degree steps
  std::pair<double, double> to_robot(double gx, double gy) const;
  std::pair<double, double> to_grid(double x, double y) const;
};

struct ValetudoServerOptions {
  std::string host = "127.0.0.1";
  int first_port = 0;    // robot i listens on first_port + i - 1; 0 = any free ports
  std::string username;  // basic auth when not empty
  std::string password;
  int32_t zone_count = 5;      // ZoneCleaningCapability/properties zoneCount.max
  int keep_alive_seconds = 5;  // as Valetudo closes idle connections
  // The state-attribute stream pushes every change, as real robots do; false: keep-alive
  // comments only, as the real mock robot.
  bool push_attributes = true;
  Duration stream_keep_alive{5'000};  // Valetudo's ": sse-keep-alive" period
};

class ValetudoServer {
 public:
  // @p backend must tick on @p executor; both outlive the server.
  ValetudoServer(Executor& executor, SimulatorBackend& backend, ValetudoServerOptions options = {});
  ~ValetudoServer();
  ValetudoServer(const ValetudoServer&) = delete;
  ValetudoServer& operator=(const ValetudoServer&) = delete;

  // Binds one port per robot (any free one) and serves; Errc::Io when a bind fails.
  Result<void> start();
  void stop();
  std::string url(RobotId robot) const;
  ValetudoFrame frame(RobotId robot) const;

  // For tests: how a real robot misbehaves.
  void refuse_next(RobotId robot, std::string message);  // next PUT: 500 with this string
  void slow_next(RobotId robot, Duration delay);         // the next request waits this long first
  void set_map_id(RobotId robot, std::string map_id);    // a new map: the frame moved
  void set_reachable(RobotId robot, bool reachable);     // unreachable: replies never come
  void drop_streams(RobotId robot);                      // ends its open event streams
  uint64_t applied(RobotId robot, const std::string& command) const;
  size_t open_streams(RobotId robot) const;

 private:
  struct Robot;
  void routes(Robot& r);
  nlohmann::json attributes(RobotId id);
  void attribute_stream(Robot& r, httplib::Response& res);
  nlohmann::json map(Robot& r);
  std::pair<int, nlohmann::json> control(Robot& r, const std::string& action);
  std::pair<int, nlohmann::json> zone_clean(Robot& r, const nlohmann::json& body);
  template <class F>
  auto on_loop(F&& fn) -> decltype(fn()) {
    return run_on(executor_, std::forward<F>(fn));
  }

  Executor& executor_;
  SimulatorBackend& backend_;
  ValetudoServerOptions options_;
  std::vector<std::unique_ptr<Robot>> robots_;
  mutable std::mutex mutex_;  // the per-robot knobs and counts
};

}  // namespace roboclean::sim
