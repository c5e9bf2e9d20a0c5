// Urgent work first: how a robot agent prices an urgent task, suspends a routine run for it,
// and tells whether a task it holds would be late here (docs/architecture.md, "Urgent work").
#include <fmt/format.h>

#include <algorithm>

#include "agents/robot_agent.hpp"

namespace roboclean {
namespace {

const BidStrategy& finish_time() {
  static const std::unique_ptr<BidStrategy> strategy = make_finish_time_strategy();
  return *strategy;
}

}  // namespace

// The run an award of @p urgent would stop: a routine task the robot is cleaning now, that an
// operator did not mark uninterruptible and that has not been suspended too often. Never an
// urgent run, never a robot an operator paused, and never while what it does is in doubt.
std::optional<TaskId> RobotAgent::suspendable_run(const Task& urgent) const {
  if (!config_.preempt.urgent(urgent) || !running_ || command_in_flight_ || checking_ ||
      maybe_started_ || !available() || status_->state == RobotState::Paused) {
    return std::nullopt;
  }
  const TaskRecord* r = host_.find_task(*running_);
  if (r == nullptr || config_.preempt.urgent(r->task) || !r->task.interruptible ||
      r->suspensions >= config_.preempt.max_suspensions) {
    return std::nullopt;
  }
  return running_;
}

// When the robot would have the urgent zone clean: behind the work it has, or, stopping its
// routine run, after the urgent work already on its list and the trip from where it stands.
std::optional<double> RobotAgent::urgent_bid(const BidContext& context, const Zone& zone) {
  const Task& task = *context.task;
  preempt_offers_.erase(task.id);
  std::optional<double> behind = finish_time().bid(context);
  std::optional<TaskId> victim = suspendable_run(task);
  if (!victim) return behind;
  std::vector<QueuedWork> ahead;
  for (const QueuedWork& q : *context.queue) {
    if (!q.running && config_.preempt.urgent(q.task) && allocated_before(q.task, task))
      ahead.push_back(q);
  }
  BidContext now = context;
  int64_t here = backend_.travel_from_here(info_.id, zone).value_or(context.out);
  now.estimate.move = here;
  now.out = here;
  now.docked = true;  // it sets off from where it stands, not from home
  now.queue = &ahead;
  std::optional<double> preempting = finish_time().bid(now);
  if (!preempting) return behind;
  // Stopping a run that still meets its deadline after the urgent work costs it nothing, so any
  // gain will do; one that would be late for it is stopped only for preempt_min_gain or more.
  const double min_gain = keeps_deadline(*victim, *preempting)
                              ? 0.0
                              : double(config_.preempt.min_gain.count()) / double(context.step_ms);
  if (behind && *behind <= *preempting + min_gain) return behind;
  preempt_offers_[task.id] = *victim;
  return preempting;
}

// Stops the routine run; the task stays here, suspended with what was swept (as last polled:
// never more than the robot did), and goes on after the urgent work. A stop that fails leaves
// the run going and the urgent task next in line.
void RobotAgent::suspend_running(TaskId urgent) {
  TaskId task = *running_;
  int32_t swept = status_ && status_->swept ? *status_->swept : 0;
  command_in_flight_ = true;
  uint64_t epoch = epoch_;
  backend_.stop_cleaning(
      info_.id, [this, task, urgent, swept, epoch, alive = alive_](Result<void> r) {
        if (!*alive || epoch != epoch_) return;
        command_in_flight_ = false;
        if (running_ != task) return;  // it ended meanwhile
        if (!r) {
          set_error(ErrorSource::Command,
                    fmt::format("could not suspend task {} for urgent task {}: {}", task, urgent,
                                r.error().message));
          host_.robot_changed(info_.id);
          return;
        }
        running_.reset();
        run_seen_busy_ = false;
        tasks_.erase(std::find(tasks_.begin(), tasks_.end(), task));
        insert_task(task);  // behind the urgent work, in allocation order
        host_.task_suspended(task, info_.id, swept);
        host_.robot_changed(info_.id);
        try_start();
      });
}

// Whether the run @p id, stopped now and started again once the urgent work is done in
// @p urgent_done steps, still ends by its deadline: the whole zone again from here (an upper
// bound: a resumed sweep skips what it swept).
bool RobotAgent::keeps_deadline(TaskId id, double urgent_done) {
  const TaskRecord* record = host_.find_task(id);
  const Zone* zone = record ? host_.find_zone(record->task.zone) : nullptr;
  if (zone == nullptr) return false;
  auto estimate = backend_.estimate(info_.id, *zone);
  if (!estimate) return false;
  BidContext c = bid_context(record->task, *estimate);
  return urgent_done + double(estimate->move + estimate->clean) <= double(c.steps_to_deadline);
}

bool RobotAgent::late_here(TaskId id) {
  const TaskRecord* record = host_.find_task(id);
  const Zone* zone = record ? host_.find_zone(record->task.zone) : nullptr;
  if (zone == nullptr || running_ == id || maybe_started_ == id) return false;
  auto estimate = backend_.estimate(info_.id, *zone);
  if (!estimate) return true;
  BidContext c = bid_context(record->task, *estimate);
  std::vector<QueuedWork> others;
  std::copy_if(c.queue->begin(), c.queue->end(), std::back_inserter(others),
               [&](const QueuedWork& q) { return q.task.id != id; });
  c.queue = &others;
  c.available = true;
  std::optional<double> finish = finish_time().bid(c);
  return !finish || *finish > double(c.steps_to_deadline);
}

}  // namespace roboclean
