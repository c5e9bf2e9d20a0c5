#include "daemon/service/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <ctime>

namespace roboclean::service {

Planner::Planner(Executor& executor, FleetControl& fleet, TaskIntake& intake)
    : executor_(executor), fleet_(fleet), intake_(intake), log_(logger("fleet")) {}

Planner::~Planner() {
  stop();
}

void Planner::stop() {
  for (auto id : timers_)
    executor_.cancel(id);
  timers_.clear();
  *alive_ = false;
  alive_ = std::make_shared<bool>(true);
}

Result<TaskRecord> Planner::make(const config::ScheduleEntry& e, TimePoint when, bool late) {
  auto zones = fleet_.zones();
  const Zone* z = find_zone(zones, e.zone);
  if (z == nullptr)
    return fail(Errc::NotFound, fmt::format("zone \"{}\" no longer exists", e.zone));
  return intake_.submit(TaskRequest{z->id, when + e.deadline, e.priority, TaskOrigin::Schedule,
                                    std::nullopt,
                                    fmt::format("schedule {}{}", format_clock(when),
                                                late ? " (made late: robocleand was down)" : "")});
}

size_t Planner::catch_up(store::Store& store) {
  const TimePoint now = executor_.now();
  size_t made = 0;
  for (const auto& e : schedule_) {
    for (int32_t minutes : e.minutes) {
      TimePoint when = last_time_of_day(now, minutes);
      if (when + e.deadline <= now) continue;  // too late to be of use: it stays missed
      auto zones = fleet_.zones();
      const Zone* z = find_zone(zones, e.zone);
      if (z == nullptr) continue;
      store::TaskFilter filter;
      filter.origin = TaskOrigin::Schedule;
      filter.zone = z->id;
      filter.limit = 100;
      auto stored = store.tasks(filter);
      if (!stored) {
        log_->error("schedule catch-up: {}", stored.error().message);
        return made;
      }
      bool done = std::any_of(stored->begin(), stored->end(),
                              [&](const TaskRecord& r) { return r.submitted >= when; });
      if (done) continue;
      if (auto r = make(e, when, true); r) {
        ++made;
        log_->warn(
            "scheduled task for zone {} at {} was missed while robocleand was down; made "
            "task {} now",
            e.zone, format_clock(when), r->task.id);
      } else {
        log_->error("missed scheduled task for zone {}: {}", e.zone, r.error().message);
      }
    }
  }
  return made;
}

void Planner::configure(const std::vector<config::ScheduleEntry>& schedule,
                        const config::AdhocGenerator& adhoc) {
  stop();
  schedule_ = schedule;
  adhoc_ = adhoc;
  for (size_t e = 0; e < schedule_.size(); ++e) {
    for (size_t t = 0; t < schedule_[e].minutes.size(); ++t)
      arm(e, t);
  }
  if (adhoc_.enabled) {
    rng_.seed(adhoc_.seed);
    arm_adhoc();
  }
}

void Planner::arm(size_t entry, size_t time) {
  std::weak_ptr<bool> alive = alive_;
  TimePoint when = next_time_of_day(executor_.now(), schedule_[entry].minutes[time]);
  timers_.push_back(executor_.schedule_at(when, [this, alive, entry, time, when] {
    if (alive.expired()) return;
    if (auto r = make(schedule_[entry], when, false); !r) {
      log_->error("scheduled task for zone {}: {}", schedule_[entry].zone, r.error().message);
    }
    arm(entry, time);
  }));
}

void Planner::arm_adhoc() {
  std::exponential_distribution<double> gap(1.0 / double(adhoc_.mean_interval.count()));
  auto delay = Duration(std::max<int64_t>(1, int64_t(gap(rng_))));
  std::weak_ptr<bool> alive = alive_;
  timers_.push_back(executor_.schedule_after(delay, [this, alive] {
    if (alive.expired()) return;
    auto zones = fleet_.zones();
    if (!zones.empty()) {
      const Zone& z = zones[std::uniform_int_distribution<size_t>(0, zones.size() - 1)(rng_)];
      auto r =
          intake_.submit(TaskRequest{z.id, executor_.now() + adhoc_.deadline, adhoc_.priority,
                                     TaskOrigin::Speech, std::nullopt, "ad hoc task (generator)"});
      if (!r) log_->error("ad hoc task: {}", r.error().message);
    }
    arm_adhoc();
  }));
}

}  // namespace roboclean::service
