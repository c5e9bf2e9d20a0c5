// Deterministic virtual time: timers fire in (time, submission) order, instantly. Both clocks
// advance together, except that step_wall() moves the wall clock alone, as NTP or an operator
// would.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <queue>
#include <unordered_map>
#include <utility>
#include <vector>

#include "base/executor.hpp"

namespace roboclean {

class VirtualExecutor final : public Executor {
 public:
  explicit VirtualExecutor(TimePoint start = TimePoint{}) : wall_start_(start) {}

  TimePoint now() const override { return wall_start_ + elapsed_; }
  SteadyTime steady_now() const override { return SteadyTime{elapsed_}; }
  TimerId schedule_after(Duration delay, Callback fn) override;
  TimerId schedule_at(TimePoint when, Callback fn) override;
  void cancel(TimerId id) override;
  // Posted callbacks run before timers, in the order they were posted.
  void post(Callback fn) override { posted_.push_back(std::move(fn)); }

  // Runs everything due up to and including wall time `until`, then sets the clock to `until`.
  // Returns the number of callbacks run.
  size_t run_until(TimePoint until) { return run_for(until - now()); }
  size_t run_for(Duration d);
  // Runs the next pending callback, advancing the clock to it. False when nothing is pending.
  bool run_one();
  // Steps the wall clock by `delta` (negative: back); monotonic timers keep their times.
  void step_wall(Duration delta) { wall_start_ += delta; }
  bool idle() const { return posted_.empty() && callbacks_.empty(); }
  size_t pending() const { return posted_.size() + callbacks_.size(); }

 private:
  using Due = std::pair<Duration, TimerId>;  // elapsed time, then submission order
  // The timer due first (monotonic or wall), skipping cancelled ones; false when none.
  bool next_due(Due& out);

  TimePoint wall_start_;
  Duration elapsed_{0};
  TimerId next_id_ = 1;
  std::unordered_map<TimerId, Callback> callbacks_;                    // live timers
  std::priority_queue<Due, std::vector<Due>, std::greater<>> steady_;  // may hold cancelled ids
  std::map<std::pair<TimePoint, TimerId>, bool> wall_;  // few: schedules at a time of day
  std::deque<Callback> posted_;
};

}  // namespace roboclean
