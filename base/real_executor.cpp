#include "base/real_executor.hpp"

#include <chrono>
#include <exception>

#include "base/caught.hpp"
#include "base/logging.hpp"

namespace roboclean {
namespace {

// How often, at most, the loop re-reads the wall clock while wall timers wait.
constexpr auto kWallRecheck = std::chrono::seconds(1);

// The exception barrier: one callback that throws must not take the agents, the API and every
// robot down with it. The throw is a bug; it is logged loudly and counted.
bool run_guarded(const Executor::Callback& fn) {
  try {
    fn();
    return true;
  } catch (const std::exception& e) {
    logger("daemon")->critical("a job on the agents' loop threw and was dropped: {}", e.what());
  } catch (...) {
    logger("daemon")->critical("a job on the agents' loop threw a non-exception and was dropped");
  }
  count_caught("agents");
  return false;
}

}  // namespace

RealExecutor::RealExecutor(WallClock wall) : wall_(std::move(wall)) {}

RealExecutor::~RealExecutor() {
  stop();
}

RealExecutor::WallClock RealExecutor::system_wall_clock() {
  return [] { return std::chrono::time_point_cast<Duration>(std::chrono::system_clock::now()); };
}

SteadyTime RealExecutor::steady_now() const {
  return std::chrono::time_point_cast<Duration>(std::chrono::steady_clock::now());
}

Executor::TimerId RealExecutor::schedule_after(Duration delay, Callback fn) {
  SteadyTime when = steady_now() + delay;
  std::lock_guard lock(mutex_);
  TimerId id = next_id_++;
  steady_timers_.emplace(std::pair{when, id}, std::move(fn));
  steady_due_.emplace(id, when);
  wake_.notify_one();
  return id;
}

Executor::TimerId RealExecutor::schedule_at(TimePoint when, Callback fn) {
  std::lock_guard lock(mutex_);
  TimerId id = next_id_++;
  wall_timers_.emplace(std::pair{when, id}, std::move(fn));
  wall_due_.emplace(id, when);
  wake_.notify_one();
  return id;
}

void RealExecutor::cancel(TimerId id) {
  std::lock_guard lock(mutex_);
  if (auto it = steady_due_.find(id); it != steady_due_.end()) {
    steady_timers_.erase(std::pair{it->second, id});
    steady_due_.erase(it);
  } else if (auto w = wall_due_.find(id); w != wall_due_.end()) {
    wall_timers_.erase(std::pair{w->second, id});
    wall_due_.erase(w);
  }
}

void RealExecutor::post(Callback fn) {
  std::lock_guard lock(mutex_);
  posted_.push_back(std::move(fn));
  wake_.notify_one();
}

Executor::Callback RealExecutor::take_due(std::chrono::steady_clock::time_point& wake) {
  if (!posted_.empty()) {
    Callback fn = std::move(posted_.front());
    posted_.pop_front();
    return fn;
  }
  const auto steady = std::chrono::steady_clock::now();
  wake = std::chrono::steady_clock::time_point::max();
  if (!steady_timers_.empty()) {
    auto first = steady_timers_.begin();
    if (first->first.first <= steady) {
      auto node = steady_timers_.extract(first);
      steady_due_.erase(node.key().second);
      return std::move(node.mapped());
    }
    wake = first->first.first;
  }
  if (!wall_timers_.empty()) {
    auto first = wall_timers_.begin();
    Duration left = first->first.first - wall_();
    if (left <= Duration::zero()) {
      auto node = wall_timers_.extract(first);
      wall_due_.erase(node.key().second);
      return std::move(node.mapped());
    }
    // The wall clock may be stepped while we sleep: look again at least every kWallRecheck.
    auto by_wall = steady + std::min<std::chrono::steady_clock::duration>(left, kWallRecheck);
    wake = std::min(wake, by_wall);
  }
  return nullptr;
}

void RealExecutor::run() {
  std::unique_lock lock(mutex_);
  loop_thread_ = std::this_thread::get_id();
  while (!stopping_) {
    std::chrono::steady_clock::time_point wake;
    Callback fn = take_due(wake);
    if (!fn) {
      if (wake == std::chrono::steady_clock::time_point::max()) {
        wake_.wait(lock);
      } else {
        wake_.wait_until(lock, wake);
      }
      continue;
    }
    lock.unlock();
    if (!run_guarded(fn)) ++failed_callbacks_;
    fn = nullptr;  // destroy captures outside the lock's scope
    lock.lock();
  }
  stopping_ = false;
}

void RealExecutor::start_thread() {
  own_thread_ = std::thread([this] { run(); });
}

void RealExecutor::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    wake_.notify_all();
  }
  if (own_thread_.joinable() && std::this_thread::get_id() != own_thread_.get_id()) {
    own_thread_.join();
  }
}

}  // namespace roboclean
