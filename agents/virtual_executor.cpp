#include "agents/virtual_executor.hpp"

#include <utility>

namespace roboclean {

Executor::TimerId VirtualExecutor::schedule_at(TimePoint when, Callback fn) {
  uint64_t id = next_seq_++;
  queue_.push(Entry{when < now_ ? now_ : when, id, std::move(fn)});
  live_.insert(id);
  return id;
}

void VirtualExecutor::cancel(TimerId id) { live_.erase(id); }

bool VirtualExecutor::run_one() {
  if (!posted_.empty()) {
    Callback fn = std::move(posted_.front());
    posted_.pop_front();
    fn();
    return true;
  }
  while (!queue_.empty()) {
    // The entry is popped right after the move, so moving out of top() is safe.
    Entry entry = std::move(const_cast<Entry&>(queue_.top()));  // NOLINT
    queue_.pop();
    if (live_.erase(entry.seq) == 0) continue;  // cancelled
    now_ = entry.when;
    entry.fn();
    return true;
  }
  return false;
}

size_t VirtualExecutor::run_until(TimePoint until) {
  size_t ran = 0;
  for (;;) {
    if (posted_.empty()) {
      while (!queue_.empty() && live_.count(queue_.top().seq) == 0) queue_.pop();
      if (queue_.empty() || queue_.top().when > until) break;
    }
    if (run_one()) ++ran;
  }
  if (now_ < until) now_ = until;
  return ran;
}

}  // namespace roboclean
