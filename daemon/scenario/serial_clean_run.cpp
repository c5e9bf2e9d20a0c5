#include "daemon/scenario/serial_clean_run.hpp"

#include <atomic>
#include <cmath>
#include <future>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "base/clock.hpp"
#include "base/real_executor.hpp"
#include "neato_serial/serial_backend.hpp"
#include "neato_serial/skey.hpp"
#include "simulator_backend/botvac/botvac_server.hpp"
#include "simulator_backend/on_loop.hpp"

namespace roboclean::scenario {
namespace {

using Steady = std::chrono::steady_clock;

FactoryMap with_pallet(const FactoryMap& map, std::optional<Cell> pallet) {
  if (!pallet) return map;
  std::vector<CellKind> cells(map.grid.cell_count());
  for (size_t i = 0; i < cells.size(); ++i)
    cells[i] = map.grid.at_index(i);
  cells[size_t(pallet->y) * size_t(map.grid.width()) + size_t(pallet->x)] = CellKind::Obstacle;
  FactoryMap out = map;
  out.grid = Grid(map.grid.width(), map.grid.height(), std::move(cells));
  return out;
}

// The robot's true centre, every 20 ms: the cells it was in, and the path after a moment.
class TruthSampler {
 public:
  explicit TruthSampler(sim::BotvacServer& server) : server_(server) {
    thread_ = std::thread([this] {
      while (!stop_) {
        sample();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~TruthSampler() {
    stop_ = true;
    thread_.join();
  }
  void start_path() {
    std::lock_guard g(mutex_);
    path_mm_ = 0;
    counting_ = true;
    last_.reset();  // not the carrying itself
  }
  double path_mm() {
    std::lock_guard g(mutex_);
    return path_mm_;
  }
  double coverage(const Rect& rect, const Grid& grid) {
    std::lock_guard g(mutex_);
    int32_t free = 0, seen = 0;
    for (int32_t y = rect.y0; y < rect.y1; ++y)
      for (int32_t x = rect.x0; x < rect.x1; ++x) {
        if (!grid.passable({x, y})) continue;
        ++free;
        seen += visited_.count({x, y}) ? 1 : 0;
      }
    return free == 0 ? 0.0 : double(seen) / free;
  }

 private:
  void sample() {
    sim::Pose p;
    server_.with_robot([&](sim::BotvacBody& b, sim::BotvacConsole&) { p = b.pose(); });
    std::lock_guard g(mutex_);
    visited_.insert({int32_t(std::floor(p.x / kCellMm)), int32_t(std::floor(p.y / kCellMm))});
    if (counting_ && last_) path_mm_ += std::hypot(p.x - last_->x, p.y - last_->y);
    last_ = p;
  }

  sim::BotvacServer& server_;
  std::mutex mutex_;
  std::set<std::pair<int32_t, int32_t>> visited_;
  std::optional<sim::Pose> last_;
  double path_mm_ = 0;
  bool counting_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace

SerialCleanResult run_serial_clean(const FactoryMap& map, const Zone& zone,
                                   const SerialCleanOptions& o) {
  SerialCleanResult result;
  sim::BotvacServerOptions so;
  so.robot = o.robot;
  so.time_scale = o.time_scale;
  so.body.seed = o.seed;
  so.identity.serial_mac = sim::BotvacServer::serial_mac_of(o.robot);
  so.identity.skey = neato_serial::set_event_key(so.identity.serial_mac).value_or("");
  auto server = sim::BotvacServer::open_pty(with_pallet(map, o.pallet), so);
  if (!server) {
    result.error = server.error().message;
    return result;
  }
  TruthSampler truth(**server);

  RealExecutor loop;
  loop.start_thread();
  neato_serial::SerialBackendConfig config;
  config.factory_map = std::make_shared<const FactoryMap>(map);
  config.robots = {{(*server)->path(), map.grid.bases()[size_t(o.robot - 1)]}};
  config.localizer.seed = o.seed * 7919 + 1;
  config.watchdog = Duration(30'000);
  SystemClock clock;
  auto backend = std::make_unique<neato_serial::SerialBackend>(loop, config, clock);
  sim::run_on(loop, [&] { backend->start(); });
  auto status = [&]() -> Result<RobotStatus> {
    std::promise<Result<RobotStatus>> p;
    sim::run_on(loop,
                [&] { backend->query_status(1, [&](Result<RobotStatus> s) { p.set_value(s); }); });
    return p.get_future().get();
  };
  if (auto e = backend->estimate(1, zone)) result.estimate_steps = e->move + e->clean;

  const auto began = Steady::now();
  std::promise<Result<void>> started;
  sim::run_on(loop,
              [&] { backend->clean_zone(1, zone, [&](Result<void> r) { started.set_value(r); }); });
  if (auto r = started.get_future().get(); !r) {
    result.error = r.error().message;
  }
  bool kidnapped = false;
  const auto give_up = began + std::chrono::minutes(20);
  while (result.error.empty() && Steady::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    auto s = status();
    if (!s) continue;
    if (o.kidnap_at && !kidnapped && s->swept.value_or(0) >= *o.kidnap_at) {
      (*server)->with_robot([](sim::BotvacBody& b, sim::BotvacConsole&) {
        sim::Pose p = b.pose();
        b.place({p.x + 2000.0 * std::cos(p.theta + 1.2), p.y + 2000.0 * std::sin(p.theta + 1.2),
                 p.theta + 2.0});
      });
      truth.start_path();
      kidnapped = true;
    }
    if (s->state == RobotState::Error) {
      result.error = s->error;
      result.lost_reported = s->error.find("localisation lost") != std::string::npos;
      break;
    }
    if (!result.swept && s->alert == kAlertRunCompleted) {
      result.swept = true;
      result.sweep_seconds =
          std::chrono::duration<double>(Steady::now() - began).count() * o.time_scale;
    }
    if (s->state == RobotState::Idle) {
      result.docked = s->docked;
      if (!result.swept) result.error = "the run ended before the end of its sweep";
      break;
    }
  }
  if (kidnapped) result.driven_after_kidnap_mm = truth.path_mm();
  result.coverage = truth.coverage(zone.rect, map.grid);
  sim::run_on(loop, [&] { backend.reset(); });
  loop.stop();
  return result;
}

}  // namespace roboclean::scenario
