// When what the robot does is in doubt (a start or stop unanswered, a lost link, a restart of
// robocleand): the run is held on this robot until its state is read again, then reconciled:
// the task it is cleaning stays running here, the rest go back to auction.
#include <fmt/format.h>

#include <algorithm>

#include "agents/robot_agent.hpp"

namespace roboclean {

void RobotAgent::begin_check() {
  checking_ = true;
  check_after_poll_ = polls_sent_;
  executor_.cancel(hold_timer_);
  hold_timer_ = executor_.schedule_after(config_.lost_run_hold, [this, alive = alive_] {
    if (*alive) give_up_check();
  });
}

std::optional<TaskId> RobotAgent::task_on_zone(ZoneId zone) const {
  for (std::optional<TaskId> first : {running_, maybe_started_}) {
    const TaskRecord* r = first ? host_.find_task(*first) : nullptr;
    if (r != nullptr && r->task.zone == zone) return first;
  }
  for (TaskId t : tasks_) {
    const TaskRecord* r = host_.find_task(t);
    if (r != nullptr && r->task.zone == zone) return t;
  }
  return std::nullopt;
}

// The robot answered after a doubt: the task it is cleaning (if it is ours) stays running here,
// so that no other robot is sent to it; a run it is not doing is re-queued.
void RobotAgent::reconcile(const RobotStatus& s) {
  checking_ = false;
  executor_.cancel(hold_timer_);
  std::optional<TaskId> match;
  if (is_in_a_run(s)) {
    if (s.zone) {
      match = task_on_zone(*s.zone);
    } else {
      match = running_ ? running_ : maybe_started_;  // the robot cannot say; the likeliest
    }
    if (!match && s.zone) {
      stop_robot();  // cleaning a zone none of our tasks needs (one cancelled while away)
    }
  }
  maybe_started_.reset();
  if (match) {
    tasks_.erase(std::find(tasks_.begin(), tasks_.end(), *match));
    tasks_.insert(tasks_.begin(), *match);
    bool known_running = running_ == match;
    running_ = match;
    run_seen_busy_ = true;
    const TaskRecord* r = host_.find_task(*match);
    if (!known_running || (r && r->task.state != TaskState::Running)) {
      run_started_ = executor_.steady_now();
      host_.task_started(*match, info_.id);
    }
    requeue_unconfirmed(match, "another of its runs was found going on");
  } else {
    // A run this agent saw start, which the robot now reports completed (a new run clears the
    // alert), ended well while out of sight. Anything else is cleaned again: the safe side.
    const TaskRecord* r = running_ ? host_.find_task(*running_) : nullptr;
    if (r != nullptr && r->task.state == TaskState::Running && s.alert == kAlertRunCompleted &&
        (!s.zone || *s.zone == r->task.zone)) {
      finish_running(true, "");
    }
    requeue_unconfirmed(std::nullopt, "was not cleaning it when checked; cleaned again");
  }
  work_dirty_ = true;
  host_.robot_changed(info_.id);
}

// Tasks recorded as running (here or in the store) that the robot is not doing go back to the
// auction: their run ended, done or not, while we could not see it.
void RobotAgent::requeue_unconfirmed(std::optional<TaskId> keep, const std::string& why) {
  if (running_ != keep) running_.reset();
  std::vector<TaskId> requeue;
  for (TaskId t : tasks_) {
    if (t == keep) continue;
    const TaskRecord* r = host_.find_task(t);
    if (r != nullptr && r->task.state == TaskState::Running) requeue.push_back(t);
  }
  for (TaskId t : requeue) {
    tasks_.erase(std::find(tasks_.begin(), tasks_.end(), t));
    report_to_manager(t, false, fmt::format("robot {} {}", info_.id, why));
  }
}

void RobotAgent::give_up_check() {
  if (!checking_ || state_ == AgentState::Allocated) return;
  hand_back_all(fmt::format("robot {} unreachable for {}; its run is presumed over", info_.id,
                            format_duration(config_.lost_run_hold)));
  host_.robot_changed(info_.id);
}

}  // namespace roboclean
