// Which open tasks a shift lead should look at: those past their deadline, and those that
// cannot make it even if a robot started on them this moment.
#pragma once

#include <cstdint>
#include <optional>

#include "agents/fleet.hpp"
#include "agents/zone.hpp"
#include "base/time.hpp"

namespace roboclean {

enum class DeadlineRisk : uint8_t { None, AtRisk, Overdue };

const char* to_string(DeadlineRisk risk);

// Overdue: the deadline has passed and the task is not finished. At risk: the time left is
// less than sweeping the zone takes (ten steps per cell; what a running task has swept so far
// counted off) - a lower bound, so a task flagged at risk is late unless something changes.
// Finished tasks and tasks of unknown zones are never flagged.
DeadlineRisk deadline_risk(const TaskRecord& task, const Zone* zone, TimePoint now, Duration step);

}  // namespace roboclean
