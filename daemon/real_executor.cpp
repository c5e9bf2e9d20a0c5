#include "daemon/real_executor.hpp"

#include <chrono>

namespace roboclean {

RealExecutor::~RealExecutor() { stop(); }

TimePoint RealExecutor::now() const {
  return std::chrono::time_point_cast<Duration>(std::chrono::system_clock::now());
}

Executor::TimerId RealExecutor::schedule_at(TimePoint when, Callback fn) {
  std::lock_guard lock(mutex_);
  TimerId id = next_id_++;
  timers_.emplace(Key{when, id}, std::move(fn));
  timer_times_.emplace(id, when);
  wake_.notify_one();
  return id;
}

void RealExecutor::cancel(TimerId id) {
  std::lock_guard lock(mutex_);
  auto it = timer_times_.find(id);
  if (it == timer_times_.end()) return;
  timers_.erase(Key{it->second, id});
  timer_times_.erase(it);
}

void RealExecutor::post(Callback fn) {
  std::lock_guard lock(mutex_);
  posted_.push_back(std::move(fn));
  wake_.notify_one();
}

void RealExecutor::run() {
  std::unique_lock lock(mutex_);
  loop_thread_ = std::this_thread::get_id();
  while (!stopping_) {
    Callback fn;
    if (!posted_.empty()) {
      fn = std::move(posted_.front());
      posted_.pop_front();
    } else if (!timers_.empty() && timers_.begin()->first.first <= now()) {
      auto node = timers_.extract(timers_.begin());
      timer_times_.erase(node.key().second);
      fn = std::move(node.mapped());
    } else if (!timers_.empty()) {
      // The system clock may jump; waking at least once a second keeps timers close.
      auto due = timers_.begin()->first.first;
      auto limit = std::chrono::system_clock::now() + std::chrono::seconds(1);
      wake_.wait_until(lock, std::min<std::chrono::system_clock::time_point>(due, limit));
      continue;
    } else {
      wake_.wait(lock);
      continue;
    }
    lock.unlock();
    fn();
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
