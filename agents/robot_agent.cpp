#include "agents/robot_agent.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <utility>

namespace roboclean {

RobotAgent::RobotAgent(RobotInfo info, Executor& executor, RobotBackend& backend, Bus& bus,
                       const BidStrategy& strategy, const AgentConfig& config, AgentHost& host)
    : info_(std::move(info)),
      executor_(executor),
      backend_(backend),
      bus_(bus),
      strategy_(strategy),
      config_(config),
      host_(host) {
  bus_.subscribe(info_.id, [this](const Message& m) { on_message(m); });
}

RobotAgent::~RobotAgent() {
  *alive_ = false;
  bus_.unsubscribe(info_.id);
  executor_.cancel(poll_timer_);
  executor_.cancel(hold_timer_);
  for (auto& [id, a] : auctions_)
    executor_.cancel(a.timer);
}

void RobotAgent::activate() {
  if (active_) return;
  active_ = true;
  poll();
}

bool RobotAgent::available() const {
  return state_ == AgentState::Allocated && !out_of_service_ && !held_ && status_ &&
         is_serviceable(*status_) && status_->error.empty() && status_->alert != kAlertBinFull;
}

RobotView RobotAgent::view() const {
  RobotView v;
  v.id = info_.id;
  v.name = info_.name;
  v.model = info_.model;
  v.agent = state_;
  v.status = status_;
  v.online = online();
  v.in_service = !out_of_service_;
  v.held = held_;
  v.last_error = last_error_;
  v.last_error_source = error_source_;
  if (error_source_ != ErrorSource::None) v.last_error_at = error_at_;
  v.tasks = tasks_;
  v.running = running_;
  v.checking = checking_;
  return v;
}

int64_t RobotAgent::steps_in(Duration d) const {
  return d.count() / std::max<int64_t>(1, config_.step.count());
}

// ---- messages ----------------------------------------------------------------------------

void RobotAgent::on_message(const Message& m) {
  switch (m.performative) {
    case Performative::Cfp:
      on_cfp(m);
      break;
    case Performative::AcceptProposal:
      on_accept(m);
      break;
    case Performative::RejectProposal:
      // Lost: suspend nothing. (Every robot agent reads every rejection: checked cheaply.)
      if (!preempt_offers_.empty() && m.value != double(info_.id)) preempt_offers_.erase(m.task);
      break;
    case Performative::CfpExchange:
      on_cfp_exchange(m);
      break;
    case Performative::Propose:
    case Performative::Refuse:
    case Performative::ProposeExchange:
      on_reply(m);
      break;
    case Performative::InformDone:
    case Performative::Failure:
      host_.task_finished(m.task, m.sender, m.performative == Performative::InformDone, m.reason);
      break;
    case Performative::RobotOnline:
    case Performative::RobotOffline:
      break;  // for the allocator
  }
}

const std::vector<QueuedWork>& RobotAgent::work() {
  if (work_dirty_) {
    work_.clear();
    for (TaskId id : tasks_) {
      const TaskRecord* r = host_.find_task(id);
      const Zone* z = r ? host_.find_zone(r->task.zone) : nullptr;
      if (r == nullptr || z == nullptr) continue;
      QueuedWork q;
      q.task = r->task;
      q.clean = Estimator::clean_time(z->rect);
      q.back = 0;
      if (auto e = backend_.estimate(info_.id, *z); e) {
        q.out = e->out;
        q.clean = e->sweep > 0 ? e->sweep : e->clean;
        q.back = e->sweep > 0 ? e->back : e->out;
      }
      work_.push_back(q);
    }
    work_dirty_ = false;
  }
  // Only the running task (always first) changes between rebuilds.
  if (!work_.empty()) {
    QueuedWork& first = work_.front();
    first.running = running_ == first.task.id;
    first.elapsed = first.running ? steps_in(executor_.steady_now() - run_started_) : 0;
  }
  return work_;
}

BidContext RobotAgent::bid_context(const Task& task, Estimate estimate) {
  BidContext c;
  c.task = &task;
  c.estimate = estimate;
  c.out = estimate.out;
  c.available = available();
  c.charge = status_ ? status_->charge : 0;
  c.docked = status_ && status_->docked;
  c.step_ms = std::max<int64_t>(1, config_.step.count());
  c.steps_to_deadline = steps_in(task.deadline - executor_.now());
  c.battery = &config_.battery;
  c.queue = &work();
  return c;
}

void RobotAgent::on_cfp(const Message& m) {
  Message reply = auction_message(Performative::Propose, m.conversation, m.task, m.sender);
  const TaskRecord* record = host_.find_task(m.task);
  const Zone* zone = record ? host_.find_zone(record->task.zone) : nullptr;
  std::optional<double> value;
  if (zone == nullptr) {
    reply.reason = "unknown task or zone";
  } else if (record->requested && *record->requested != info_.id) {
    reply.reason = fmt::format("robot {} was asked for", *record->requested);
  } else if (!available()) {
    reply.reason = state_ == AgentState::Unallocated ? "robot offline"
                   : out_of_service_                 ? "robot out of service"
                   : held_                           ? "robot held by an operator"
                                                     : "robot unavailable";
  } else if (auto estimate = backend_.estimate(info_.id, *zone); !estimate) {
    reply.reason = estimate.error().message;
  } else {
    BidContext c = bid_context(record->task, *estimate);
    // A re-auction of a task this robot holds: price it as if it were not on the list yet, so
    // the bid compares with the other robots' on equal terms.
    std::vector<QueuedWork> others;
    if (record->robot == info_.id &&
        std::find(tasks_.begin(), tasks_.end(), m.task) != tasks_.end()) {
      std::copy_if(c.queue->begin(), c.queue->end(), std::back_inserter(others),
                   [&](const QueuedWork& q) { return q.task.id != m.task; });
      c.queue = &others;
    }
    // Urgent work is priced by when the robot would really have it done (from where it is, and
    // stopping a routine run for it when that is sooner); the rest by the fleet's strategy.
    value = config_.preempt.urgent(record->task) ? urgent_bid(c, *zone) : strategy_.bid(c);
    if (!value) reply.reason = "strategy refused";
  }
  reply.performative = value ? Performative::Propose : Performative::Refuse;
  reply.value = value.value_or(0.0);
  bus_.send(std::move(reply));
}

void RobotAgent::insert_task(TaskId task) {
  auto before = [this](TaskId a, TaskId b) {
    const TaskRecord* ra = host_.find_task(a);
    const TaskRecord* rb = host_.find_task(b);
    return ra && rb && allocated_before(ra->task, rb->task);
  };
  // The running task stays first; the rest are kept in allocation order.
  auto first = tasks_.begin() + (running_ ? 1 : 0);
  tasks_.insert(std::upper_bound(first, tasks_.end(), task, before), task);
  work_dirty_ = true;
}

void RobotAgent::on_accept(const Message& m) {
  const TaskRecord* record = host_.find_task(m.task);
  if (record == nullptr || is_final(record->task.state)) return;  // cancelled meanwhile
  if (std::find(tasks_.begin(), tasks_.end(), m.task) != tasks_.end()) return;
  // The allocator records every award before the accept arrives; an accept for a task it gave
  // to another robot (a re-auction it did not carry out) is void.
  if (record->robot != info_.id) return;
  if (!available()) {
    report_to_manager(m.task, false, "robot became unavailable before the award arrived");
    return;
  }
  insert_task(m.task);
  auto offer = preempt_offers_.extract(m.task);
  if (offer && suspendable_run(record->task) == offer.mapped()) suspend_running(m.task);
  host_.robot_changed(info_.id);
  try_start();
}

void RobotAgent::tell_allocator(Performative performative, std::string reason) {
  Message m;
  m.performative = performative;
  m.sender = info_.id;
  m.receiver = kAllocatorAgent;
  m.reason = std::move(reason);
  bus_.send(std::move(m));
}

// ---- contractor role ---------------------------------------------------------------------

void RobotAgent::report_to_manager(TaskId task, bool done, const std::string& reason) {
  const TaskRecord* record = host_.find_task(task);
  Message m;
  m.performative = done ? Performative::InformDone : Performative::Failure;
  m.sender = info_.id;
  m.receiver = record && record->manager ? *record->manager : kAllocatorAgent;
  m.task = task;
  m.reason = reason;
  if (m.receiver == kAllocatorAgent) {
    host_.task_finished(task, info_.id, done, reason);  // no manager: tell the allocator directly
    return;
  }
  bus_.send(std::move(m));
}

void RobotAgent::withdraw(TaskId task) {
  auto it = std::find(tasks_.begin(), tasks_.end(), task);
  if (it == tasks_.end()) return;
  if (running_ == task || maybe_started_ == task) {
    running_.reset();
    maybe_started_.reset();
    ++epoch_;
    command_in_flight_ = false;
    stop_robot();
  }
  tasks_.erase(std::find(tasks_.begin(), tasks_.end(), task));
  work_dirty_ = true;
  host_.robot_changed(info_.id);
}

bool RobotAgent::releasable(TaskId task) const {
  auto it = std::find(tasks_.begin(), tasks_.end(), task);
  if (it == tasks_.end() || running_ == task || maybe_started_ == task) return false;
  return !(command_in_flight_ && it == tasks_.begin());  // the robot may be starting it
}

bool RobotAgent::release(TaskId task) {
  if (!releasable(task)) return false;
  tasks_.erase(std::find(tasks_.begin(), tasks_.end(), task));
  work_dirty_ = true;
  host_.robot_changed(info_.id);
  return true;
}

// Stops the run and sends the robot home. A robot out of reach gets the stop when it is back,
// so that a cancelled run does not go on unseen.
void RobotAgent::stop_robot() {
  stop_owed_ = false;
  backend_.stop_cleaning(info_.id, [this, alive = alive_](Result<void> r) {
    if (!*alive) return;
    if (!r) {
      stop_owed_ = r.error().code != Errc::Rejected;  // rejected: it was not cleaning
      return;
    }
    backend_.send_to_base(info_.id, [](Result<void>) {});
  });
}

void RobotAgent::shutdown(bool send_home) {
  executor_.cancel(poll_timer_);
  active_ = false;
  if (send_home && status_ && !status_->docked && state_ == AgentState::Allocated) {
    backend_.send_to_base(info_.id, [](Result<void>) {});
  }
}

void RobotAgent::adopt(TaskId task, bool was_running) {
  if (std::find(tasks_.begin(), tasks_.end(), task) != tasks_.end()) return;
  if (was_running && !running_) {
    tasks_.insert(tasks_.begin(), task);
    running_ = task;
  } else {
    insert_task(task);
  }
  // The first task may have been started just before robocleand stopped, its reply unrecorded.
  if (!running_) maybe_started_ = tasks_.front();
  work_dirty_ = true;
  begin_check();
  host_.robot_changed(info_.id);
}

void RobotAgent::poll_now() {
  if (!active_) return;
  if (poll_in_flight_) {  // it may have been read before the change: ask again once answered
    poll_again_ = true;
    return;
  }
  executor_.cancel(poll_timer_);
  poll();
}

void RobotAgent::poll() {
  if (!active_) return;
  // While the last poll is unanswered, asking again would only build a queue of stale polls.
  if (!poll_in_flight_) {
    poll_in_flight_ = true;
    uint64_t seq = ++polls_sent_;
    backend_.query_status(info_.id, [this, seq, alive = alive_](Result<RobotStatus> s) {
      if (!*alive) return;
      poll_in_flight_ = false;
      on_status(std::move(s), seq);
      if (*alive && std::exchange(poll_again_, false)) poll_now();
    });
  }
  poll_timer_ = executor_.schedule_after(config_.poll_interval, [this, alive = alive_] {
    if (*alive) poll();
  });
}

void RobotAgent::on_status(Result<RobotStatus> result, uint64_t seq) {
  if (!result) {
    set_error(ErrorSource::Poll, result.error().message);
    bool definite = result.error().code == Errc::Offline || result.error().code == Errc::NotFound;
    // An adopted robot that does not answer is offline too: what it had not begun goes back.
    bool holds_more = checking_ && tasks_.size() > 1;
    if ((state_ == AgentState::Allocated || holds_more) &&
        (definite || ++failed_polls_ >= config_.offline_after_failures)) {
      go_offline(last_error_);
    }
    return;
  }
  failed_polls_ = 0;
  clear_error(ErrorSource::Poll);
  if (held_ && result->docked) held_ = false;  // recalled by an operator, and home now
  bool was_available = available();
  bool changed = !status_ || status_->state != result->state || status_->action != result->action ||
                 status_->charge != result->charge || status_->docked != result->docked ||
                 status_->alert != result->alert || status_->error != result->error;
  status_ = std::move(*result);
  if (state_ == AgentState::Unallocated) {
    state_ = AgentState::Allocated;
    clear_error(ErrorSource::Command);
    tell_allocator(Performative::RobotOnline);
    changed = true;
  }
  if (checking_) {
    // Only a poll sent after the doubt arose tells what the robot does now.
    if (seq > check_after_poll_) reconcile(*status_);
  } else {
    check_running(*status_);
  }
  if (stop_owed_ && !command_in_flight_ && !running_ && !maybe_started_) {
    if (is_in_a_run(*status_)) {
      stop_robot();
    } else {
      stop_owed_ = false;
    }
  }
  if (status_->state == RobotState::Error && !tasks_.empty()) {
    hand_back_all(fmt::format("robot {} error: {}", info_.id,
                              status_->error.empty() ? "unknown" : status_->error));
  }
  try_start();
  if (changed) host_.robot_changed(info_.id);
  if (!was_available && available()) {
    // A robot back in service: tasks nobody could take may be announced again.
    tell_allocator(Performative::RobotOnline);
  }
}

void RobotAgent::check_running(const RobotStatus& s) {
  if (!running_ || command_in_flight_) return;
  if (is_cleaning(s)) {
    run_seen_busy_ = true;
    return;
  }
  if (s.state == RobotState::Paused) return;
  if (s.alert == kAlertRunCompleted) return finish_running(true, "");
  if (s.alert == kAlertRunIncomplete || s.alert == kAlertBinFull || !s.error.empty() ||
      s.state == RobotState::Error) {
    return finish_running(false, s.error.empty() ? "run ended incomplete" : s.error);
  }
  // A robot that does not report run-end alerts: the sweep ended when it left cleaning.
  if (run_seen_busy_) finish_running(true, "");
}

void RobotAgent::finish_running(bool done, const std::string& reason) {
  TaskId task = *running_;
  running_.reset();
  tasks_.erase(std::find(tasks_.begin(), tasks_.end(), task));
  work_dirty_ = true;
  report_to_manager(task, done, reason);
  host_.robot_changed(info_.id);
}

void RobotAgent::try_start() {
  if (running_ || maybe_started_ || checking_ || command_in_flight_ || tasks_.empty() ||
      !available()) {
    return;
  }
  if (status_->state != RobotState::Idle) return;  // still driving home from the last zone
  TaskId task = tasks_.front();
  const TaskRecord* record = host_.find_task(task);
  if (record != nullptr && host_.settling() && !config_.preempt.urgent(record->task)) return;
  const Zone* zone = record ? host_.find_zone(record->task.zone) : nullptr;
  if (zone == nullptr) {
    tasks_.erase(tasks_.begin());
    work_dirty_ = true;
    report_to_manager(task, false, "zone no longer exists");
    return;
  }
  command_in_flight_ = true;
  uint64_t epoch = epoch_;
  auto started = [this, task, epoch, alive = alive_](Result<void> r) {
    if (!*alive) return;
    if (epoch != epoch_) return;  // the task list was reset meanwhile
    command_in_flight_ = false;
    if (std::find(tasks_.begin(), tasks_.end(), task) == tasks_.end()) return;  // withdrawn
    if (r) {
      running_ = task;
      run_started_ = executor_.steady_now();
      run_seen_busy_ = false;
      if (status_) status_->alert.clear();  // the last run's alert no longer applies
      clear_error(ErrorSource::Command);
      host_.task_started(task, info_.id);
      return;
    }
    set_error(ErrorSource::Command, r.error().message);
    switch (r.error().code) {
      case Errc::Timeout:
      case Errc::Transport:
        // The command may have reached the robot: the next status says whether it started.
        maybe_started_ = task;
        begin_check();
        break;
      case Errc::Rejected:
      case Errc::NotOnBase:
        // Keep the task; try again after the next poll (battery charging, robot busy). A robot
        // stopped out on the floor (a run suspended for urgent work) charges only at home.
        if (status_ && !status_->docked && status_->state == RobotState::Idle) {
          backend_.send_to_base(info_.id, [](Result<void>) {});
        }
        break;
      case Errc::Offline:
        go_offline(last_error_);
        break;
      default:
        tasks_.erase(std::find(tasks_.begin(), tasks_.end(), task));
        work_dirty_ = true;
        report_to_manager(task, false, last_error_);
        break;
    }
    host_.robot_changed(info_.id);
  };
  // A suspended task goes on where it stopped (a robot that cannot resume starts it again).
  if (record->task.state == TaskState::Suspended) {
    backend_.resume_zone(info_.id, *zone, record->swept, std::move(started));
  } else {
    backend_.clean_zone(info_.id, *zone, std::move(started));
  }
}

void RobotAgent::hand_back_all(const std::string& reason) {
  std::vector<TaskId> tasks = std::move(tasks_);
  tasks_.clear();
  work_dirty_ = true;
  running_.reset();
  maybe_started_.reset();
  checking_ = false;
  executor_.cancel(hold_timer_);
  command_in_flight_ = false;
  ++epoch_;
  for (TaskId t : tasks)
    report_to_manager(t, false, reason);
}

void RobotAgent::go_offline(const std::string& reason) {
  // A lost link does not stop a robot: the run it has (or may have, if a start was on its way)
  // stays with it until the robot is heard from again; the tasks it had not begun go back.
  std::optional<TaskId> keep = running_ ? running_ : maybe_started_;
  if (!keep && command_in_flight_ && !tasks_.empty()) keep = tasks_.front();
  std::string why = fmt::format("robot {} offline: {}", info_.id, reason);
  if (keep) {
    if (!running_) maybe_started_ = keep;
    command_in_flight_ = false;
    ++epoch_;  // the start command's late reply is not needed: the check decides
    std::vector<TaskId> others;
    for (TaskId t : tasks_) {
      if (t != *keep) others.push_back(t);
    }
    tasks_ = {*keep};
    work_dirty_ = true;
    for (TaskId t : others)
      report_to_manager(t, false, why);
    if (!checking_) begin_check();
  } else {
    hand_back_all(why);
  }
  state_ = AgentState::Unallocated;
  tell_allocator(Performative::RobotOffline, reason);
  host_.robot_changed(info_.id);
}

}  // namespace roboclean
