#include "agents/deadline_risk.hpp"

#include <algorithm>

#include "agents/estimates.hpp"

namespace roboclean {

const char* to_string(DeadlineRisk risk) {
  switch (risk) {
    case DeadlineRisk::None:
      return "none";
    case DeadlineRisk::AtRisk:
      return "at_risk";
    case DeadlineRisk::Overdue:
      return "overdue";
  }
  return "none";
}

DeadlineRisk deadline_risk(const TaskRecord& t, const Zone* zone, TimePoint now, Duration step) {
  if (is_final(t.task.state) || zone == nullptr) return DeadlineRisk::None;
  if (now >= t.task.deadline) return DeadlineRisk::Overdue;
  Duration sweep = step * Estimator::clean_time(zone->rect);
  if (t.task.state == TaskState::Running && t.started) {
    sweep = std::max(Duration::zero(), sweep - (now - *t.started));
  }
  return t.task.deadline - now < sweep ? DeadlineRisk::AtRisk : DeadlineRisk::None;
}

}  // namespace roboclean
