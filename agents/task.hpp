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
enum class TaskState : uint8_t { Queued, Announced, Allocated, Running, Done, Failed, Cancelled };

struct Task {
  TaskId id = 0;
  ZoneId zone = 0;
  TimePoint deadline{};
  int32_t priority = 1;  // smaller is more important
  TaskOrigin origin = TaskOrigin::Operator;
  uint64_t arrival = 0;  // order in which the system received it
  TaskState state = TaskState::Queued;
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
