#include "base/virtual_executor.hpp"

#include <algorithm>
#include <utility>

namespace roboclean {

Executor::TimerId VirtualExecutor::schedule_after(Duration delay, Callback fn) {
  TimerId id = next_id_++;
  callbacks_.emplace(id, std::move(fn));
  steady_.push({elapsed_ + std::max(delay, Duration{0}), id});
  return id;
}

Executor::TimerId VirtualExecutor::schedule_at(TimePoint when, Callback fn) {
  TimerId id = next_id_++;
  callbacks_.emplace(id, std::move(fn));
  wall_.emplace(std::pair{when, id}, true);
  return id;
}

void VirtualExecutor::cancel(TimerId id) {
  callbacks_.erase(id);
}

bool VirtualExecutor::next_due(Due& out) {
  while (!steady_.empty() && !callbacks_.contains(steady_.top().second))
    steady_.pop();
  while (!wall_.empty() && !callbacks_.contains(wall_.begin()->first.second))
    wall_.erase(wall_.begin());
  bool found = false;
  if (!steady_.empty()) {
    out = {std::max(steady_.top().first, elapsed_), steady_.top().second};
    found = true;
  }
  if (!wall_.empty()) {
    const auto& [when, id] = wall_.begin()->first;
    Due w{std::max(when - wall_start_, elapsed_), id};
    if (!found || w < out) out = w;
    found = true;
  }
  return found;
}

bool VirtualExecutor::run_one() {
  if (!posted_.empty()) {
    Callback fn = std::move(posted_.front());
    posted_.pop_front();
    fn();
    return true;
  }
  Due next;
  if (!next_due(next)) return false;
  if (!steady_.empty() && steady_.top().second == next.second) {
    steady_.pop();
  } else {
    wall_.erase(wall_.begin());
  }
  elapsed_ = next.first;
  auto node = callbacks_.extract(next.second);
  node.mapped()();
  return true;
}

size_t VirtualExecutor::run_for(Duration d) {
  const Duration until = elapsed_ + std::max(d, Duration{0});
  size_t ran = 0;
  for (;;) {
    Due next;
    if (posted_.empty() && (!next_due(next) || next.first > until)) break;
    if (run_one()) ++ran;
  }
  if (elapsed_ < until) elapsed_ = until;
  return ran;
}

}  // namespace roboclean
