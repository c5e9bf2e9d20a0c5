#include "neato_client/work_pool.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>

namespace roboclean::neato {

WorkPool::WorkPool(size_t threads) {
  for (size_t i = 0; i < std::max<size_t>(threads, 1); ++i)
    threads_.emplace_back([this] { run(); });
}

WorkPool::~WorkPool() {
  stop();
}

void WorkPool::submit(const std::string& key, std::function<void()> job) {
  {
    std::lock_guard g(mutex_);
    if (stopping_) return;
    Strand& s = strands_[key];
    s.jobs.push_back(std::move(job));
    if (s.active) return;
    s.active = true;
    ready_.push_back(key);
  }
  wake_.notify_one();
}

size_t WorkPool::queued() const {
  std::lock_guard g(mutex_);
  size_t n = 0;
  for (const auto& [key, strand] : strands_)
    n += strand.jobs.size();
  return n;
}

void WorkPool::stop() {
  {
    std::lock_guard g(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

void WorkPool::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !ready_.empty(); });
    if (stopping_) return;
    std::string key = std::move(ready_.front());
    ready_.pop_front();
    Strand& s = strands_[key];
    auto job = std::move(s.jobs.front());
    s.jobs.pop_front();
    lock.unlock();
    // The last barrier: a job that throws must not take the worker (and the daemon) with it.
    // Jobs complete their own callbacks (NeatoBackend catches first); this only logs.
    try {
      job();
    } catch (const std::exception& e) {
      spdlog::error("neato: a job for {} threw: {}", key, e.what());
    } catch (...) {
      spdlog::error("neato: a job for {} threw a non-standard exception", key);
    }
    lock.lock();
    Strand& after = strands_[key];
    if (after.jobs.empty()) {
      strands_.erase(key);  // idle strands take no memory
    } else {
      ready_.push_back(key);
      wake_.notify_one();
    }
  }
}

}  // namespace roboclean::neato
