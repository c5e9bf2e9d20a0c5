// Cleaning tasks (docs/architecture.md, "The factory model").
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "agents/zone.hpp"
#include "base/time.hpp"

namespace roboclean {

using TaskId = int64_t;
using RobotId = int32_t;

enum class TaskOrigin : uint8_t { Schedule, Operator, Speech, Allergen };
// Suspended: begun, then stopped for urgent work; it stays on its robot (or is auctioned again)
// and goes on from where it got to.
enum class TaskState : uint8_t {
  Queued,
  Announced,
  Allocated,
  Running,
  Suspended,
  Done,
  Failed,
  Cancelled
};

struct Task {
  TaskId id = 0;
  ZoneId zone = 0;
  TimePoint deadline{};
  int32_t priority = 1;  // smaller is more important
  TaskOrigin origin = TaskOrigin::Operator;
  uint64_t arrival = 0;  // order in which the system received it
  TaskState state = TaskState::Queued;
  bool interruptible = true;  // false: an operator said urgent work must not suspend it
};

// Which tasks may take a busy robot, and how often a task may be suspended for them.
struct PreemptPolicy {
  bool enabled = true;          // [fleet] preempt = "urgent" (true) | "never"
  int32_t priority = 0;         // [fleet] preempt_priority: this or more important is urgent
  int32_t max_suspensions = 3;  // a task suspended this often runs to its end
  // [fleet] preempt_min_gain: a routine run that would miss its deadline for the urgent work is
  // stopped only when that gets the urgent zone clean at least this much sooner than waiting
  // for the run to end; one that keeps its deadline anyway, whenever it is sooner at all.
  // Chosen on the urgent family's seeds 1-100 (docs/allocation.md).
  Duration min_gain{600'000};
  bool urgent(const Task& t) const { return enabled && t.priority <= priority; }
  bool operator==(const PreemptPolicy&) const = default;
};

// Allocation order: priority, then deadline, then arrival.
inline bool allocated_before(const Task& a, const Task& b) {
  if (a.priority != b.priority) return a.priority < b.priority;
  if (a.deadline != b.deadline) return a.deadline < b.deadline;
  return a.arrival < b.arrival;
}

inline bool is_final(TaskState s) {
  return s == TaskState::Done || s == TaskState::Failed || s == TaskState::Cancelled;
}

const char* to_string(TaskState state);
const char* to_string(TaskOrigin origin);
std::optional<TaskState> task_state_from_string(std::string_view text);
std::optional<TaskOrigin> task_origin_from_string(std::string_view text);

}  // namespace roboclean
