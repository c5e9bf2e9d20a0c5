// An emulated Botvac for the backend's tests: its console on a pty behind a stable symlink (as
// /dev/serial/by-id names a real one), and a thread that notes every cell its true centre
// passes through, for coverage measured on the truth rather than on the robot's estimate.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <utility>

#include "agents/factory_map.hpp"
#include "neato_serial/skey.hpp"
#include "simulator_backend/botvac/botvac_server.hpp"

namespace roboclean::testing {

struct EmulatedRobot {
  static Result<std::unique_ptr<EmulatedRobot>> open(const FactoryMap& floor, RobotId id,
                                                     std::string link, double time_scale = 3.0) {
    sim::BotvacServerOptions o;
    o.robot = id;
    o.time_scale = time_scale;
    o.scan_time = Duration(10);
    o.identity.serial_mac = sim::BotvacServer::serial_mac_of(id);
    o.identity.skey = neato_serial::set_event_key(o.identity.serial_mac).value_or("");
    o.clean_times.dock_reach_mm = 1500;
    auto server = sim::BotvacServer::open_pty(floor, o);
    if (!server) return std::unexpected(server.error());
    auto r = std::make_unique<EmulatedRobot>();
    r->server = std::move(*server);
    r->link = std::move(link);
    r->relink();
    r->sampler = std::thread([raw = r.get()] { raw->sample(); });
    return r;
  }
  ~EmulatedRobot() {
    stop = true;
    if (sampler.joinable()) sampler.join();
  }

  void relink() {
    std::filesystem::remove(link);
    std::filesystem::create_symlink(server->path(), link);
  }
  sim::Pose pose() {
    sim::Pose p;
    server->with_robot([&](sim::BotvacBody& b, sim::BotvacConsole&) { p = b.pose(); });
    return p;
  }
  bool moving() {
    bool m = false;
    server->with_robot([&](sim::BotvacBody& b, sim::BotvacConsole&) { m = b.moving(); });
    return m;
  }
  bool on_base() {
    bool on = false;
    server->with_robot(
        [&](sim::BotvacBody& b, sim::BotvacConsole& c) { on = b.on_base() && !c.test_mode(); });
    return on;
  }
  bool fallen() {
    bool f = false;
    server->with_robot([&](sim::BotvacBody& b, sim::BotvacConsole&) { f = b.fallen(); });
    return f;
  }
  double closest_to_drop_mm() {
    double d = 0;
    server->with_robot(
        [&](sim::BotvacBody& b, sim::BotvacConsole&) { d = b.closest_to_drop_mm(); });
    return d;
  }
  bool has_been_in(Cell c) {
    std::lock_guard g(mutex);
    return visited.count({c.x, c.y}) != 0;
  }
  // The share of @p rect's free cells (on @p grid) the robot's centre has been in.
  double covered(const Rect& rect, const Grid& grid) {
    std::lock_guard g(mutex);
    int32_t free = 0, seen = 0;
    for (int32_t y = rect.y0; y < rect.y1; ++y)
      for (int32_t x = rect.x0; x < rect.x1; ++x) {
        if (!grid.passable({x, y})) continue;
        ++free;
        seen += visited.count({x, y}) ? 1 : 0;
      }
    return free == 0 ? 0.0 : double(seen) / free;
  }

  std::unique_ptr<sim::BotvacServer> server;
  std::string link;

 private:
  void sample() {
    while (!stop) {
      const sim::Pose p = pose();
      {
        std::lock_guard g(mutex);
        visited.insert({int32_t(std::floor(p.x / kCellMm)), int32_t(std::floor(p.y / kCellMm))});
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  std::mutex mutex;
  std::set<std::pair<int32_t, int32_t>> visited;
  std::atomic<bool> stop{false};
  std::thread sampler;
};

}  // namespace roboclean::testing
