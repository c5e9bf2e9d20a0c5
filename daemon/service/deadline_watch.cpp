#include "daemon/service/deadline_watch.hpp"

#include "daemon/api/json.hpp"

namespace roboclean::service {

DeadlineWatch::DeadlineWatch(Executor& executor, FleetControl& fleet, api::Metrics& metrics,
                             Record record, Duration step, Duration period)
    : executor_(executor),
      fleet_(fleet),
      metrics_(metrics),
      record_(std::move(record)),
      step_(step),
      period_(period) {}

DeadlineWatch::~DeadlineWatch() {
  stop();
}

void DeadlineWatch::start() {
  if (running_) return;
  running_ = true;
  check();
}

void DeadlineWatch::stop() {
  running_ = false;
  executor_.cancel(timer_);
}

void DeadlineWatch::check() {
  const TimePoint now = executor_.now();
  const auto zones = fleet_.zones();
  int64_t overdue = 0, at_risk = 0;
  std::map<TaskId, DeadlineRisk> flagged;
  for (const TaskRecord& t : fleet_.tasks()) {
    DeadlineRisk risk = deadline_risk(t, find_zone(zones, std::to_string(t.task.zone)), now, step_);
    if (risk == DeadlineRisk::None) continue;
    (risk == DeadlineRisk::Overdue ? overdue : at_risk) += 1;
    flagged[t.task.id] = risk;
    auto before = flagged_.find(t.task.id);
    if (before == flagged_.end() || before->second != risk) {
      record_("deadline", {{"task", t.task.id},
                           {"zone", t.task.zone},
                           {"risk", to_string(risk)},
                           {"deadline", api::format_time(t.task.deadline)},
                           {"robot", t.robot ? nlohmann::json(*t.robot) : nlohmann::json()}});
    }
  }
  flagged_ = std::move(flagged);
  metrics_.deadlines(overdue, at_risk);
  if (running_) timer_ = executor_.schedule_after(period_, [this] { check(); });
}

}  // namespace roboclean::service
