// Deterministic virtual time: timers fire in (time, submission) order, instantly.
#pragma once

#include <cstdint>
#include <deque>
#include <queue>
#include <unordered_set>
#include <vector>

#include "agents/executor.hpp"

namespace roboclean {

class VirtualExecutor final : public Executor {
 public:
  explicit VirtualExecutor(TimePoint start = TimePoint{}) : now_(start) {}

  TimePoint now() const override { return now_; }
  TimerId schedule_at(TimePoint when, Callback fn) override;
  void cancel(TimerId id) override;
  // Posted callbacks run before timers, in the order they were posted.
  void post(Callback fn) override { posted_.push_back(std::move(fn)); }

  // Runs everything due up to and including `until`, then sets the clock to `until`.
  // Returns the number of callbacks run.
  size_t run_until(TimePoint until);
  size_t run_for(Duration d) { return run_until(now_ + d); }
  // Runs the next pending callback, advancing the clock to it. False when nothing is pending.
  bool run_one();
  bool idle() const { return posted_.empty() && live_.empty(); }
  size_t pending() const { return posted_.size() + live_.size(); }

 private:
  struct Entry {
    TimePoint when;
    uint64_t seq;
    Callback fn;
  };
  struct Later {
    bool operator()(const Entry& a, const Entry& b) const {
      return a.when != b.when ? a.when > b.when : a.seq > b.seq;
    }
  };

  TimePoint now_;
  uint64_t next_seq_ = 1;
  std::priority_queue<Entry, std::vector<Entry>, Later> queue_;
  std::unordered_set<uint64_t> live_;  // scheduled, not yet run or cancelled
  std::deque<Callback> posted_;
};

}  // namespace roboclean
