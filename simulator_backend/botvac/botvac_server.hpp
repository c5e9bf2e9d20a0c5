// Serves an emulated Botvac's console on a pty, from its own thread, with the physics running
// in real time (or faster) between commands: `roboclean sim serial` and the tests.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "agents/factory_map.hpp"
#include "agents/task.hpp"
#include "base/result.hpp"
#include "serial_link/pty.hpp"
#include "simulator_backend/botvac/botvac_console.hpp"

namespace roboclean::sim {

struct BotvacServerOptions {
  RobotId robot = 1;  // its base is the map's base of this robot
  // Model, serial and what SetEvent takes; an empty serial_mac is serial_mac_of(robot).
  BotvacIdentity identity;
  BodyConfig body;
  BotvacConsole::CleanTimes clean_times;
  double time_scale = 1.0;  // emulated seconds per real second
  Duration scan_time{200};  // a GetLDSScan reply takes this long (real time) to come
};

class BotvacServer {
 public:
  static Result<std::unique_ptr<BotvacServer>> open_pty(const FactoryMap& map,
                                                        BotvacServerOptions options);
  ~BotvacServer();
  BotvacServer(const BotvacServer&) = delete;
  BotvacServer& operator=(const BotvacServer&) = delete;

  static std::string serial_mac_of(RobotId robot);

  const std::string& path() const { return pty_.path; }
  // Runs @p f on the body and console between two commands (fault injection, checks).
  void with_robot(const std::function<void(BotvacBody&, BotvacConsole&)>& f);
  // As a pulled cable: the pty goes away; the robot runs on with its last move.
  void unplug();
  // Plugged in again: a new pty (a new path), the robot as it is by now.
  Result<void> replug();

 private:
  BotvacServer(const FactoryMap& map, BotvacServerOptions options, PtyPair pty);
  void serve();
  void catch_up();

  FactoryMap map_;
  BotvacServerOptions options_;
  BotvacBody body_;
  BotvacConsole console_;
  PtyPair pty_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace roboclean::sim
