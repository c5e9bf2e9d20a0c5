#include "agents/allocator_agent.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace roboclean {

bool AllocatorAgent::QueueOrder::operator()(TaskId a, TaskId b) const {
  return allocated_before(self->tasks_.at(a).task, self->tasks_.at(b).task);
}

AllocatorAgent::AllocatorAgent(Executor& executor, RobotBackend& backend, Bus& bus,
                               std::unique_ptr<BidStrategy> strategy, AllocatorConfig config,
                               std::vector<Zone> zones)
    : executor_(executor),
      backend_(backend),
      bus_(bus),
      strategy_(std::move(strategy)),
      config_(config),
      rng_(config.seed) {
  for (Zone& z : zones)
    zones_[z.id] = std::move(z);
  bus_.subscribe(kAllocatorAgent, [this](const Message& m) { on_message(m); });
}

AllocatorAgent::~AllocatorAgent() {
  *alive_ = false;
  executor_.cancel(discover_timer_);
  executor_.cancel(adoption_timer_);
  executor_.cancel(parked_timer_);
  executor_.cancel(settle_timer_);
  bus_.unsubscribe(kAllocatorAgent);
  agents_.clear();
}

void AllocatorAgent::start() {
  if (started_) return;
  started_ = true;
  backend_.on_status_changed([this, alive = alive_](RobotId robot) {
    if (!*alive) return;
    if (RobotAgent* a = agent(robot)) a->poll_now();
  });
  discover();
}

void AllocatorAgent::shutdown(bool send_robots_home) {
  executor_.cancel(discover_timer_);
  started_ = false;
  for (auto& [id, a] : agents_)
    a->shutdown(send_robots_home);
}

void AllocatorAgent::discover() {
  backend_.discover([this, alive = alive_](Result<std::vector<RobotInfo>> robots) {
    if (!*alive || !started_) return;
    if (robots) {
      for (RobotInfo& info : *robots) {
        if (agents_.count(info.id) != 0) continue;  // a known robot keeps its agent
        RobotId id = info.id;
        AgentHost& host = *this;
        agents_.emplace(id, std::make_unique<RobotAgent>(std::move(info), executor_, backend_, bus_,
                                                         *strategy_, config_.agent, host));
        participants_.insert(std::upper_bound(participants_.begin(), participants_.end(), id), id);
        if (auto waiting = awaiting_robot_.extract(id)) {
          for (TaskId t : waiting.mapped()) {
            const TaskRecord& r = tasks_.at(t);
            if (!is_final(r.task.state) && r.robot == id) {
              agents_.at(id)->adopt(t, r.task.state == TaskState::Running);
            }
          }
        }
        if (auto out = kept_out_of_service_.extract(id)) {
          agents_.at(id)->command(RobotCommand::OutOfService, out.mapped(), [](Result<void>) {});
        }
        agents_.at(id)->activate();
      }
      if (!robots->empty()) schedule_pump();  // tasks queued while there was nobody to ask
    }
    discover_timer_ = executor_.schedule_after(config_.discover_interval, [this, alive] {
      if (*alive) discover();
    });
  });
}

uint64_t AllocatorAgent::random() {
  // splitmix64, seeded from the config: the same seed picks the same managers.
  uint64_t z = (rng_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

RobotAgent* AllocatorAgent::agent(RobotId id) {
  auto it = agents_.find(id);
  return it == agents_.end() ? nullptr : it->second.get();
}

// A call for proposals has every robot agent look up the same task and zone in turn, so the
// last answer is kept (map nodes do not move; erasing one clears it).
const Zone* AllocatorAgent::find_zone(ZoneId id) const {
  if (last_zone_ != nullptr && last_zone_->id == id) return last_zone_;
  auto it = zones_.find(id);
  if (it == zones_.end()) return nullptr;
  return last_zone_ = &it->second;
}

const TaskRecord* AllocatorAgent::find_task(TaskId id) const {
  if (last_task_ != nullptr && last_task_->task.id == id) return last_task_;
  auto it = tasks_.find(id);
  if (it == tasks_.end()) return nullptr;
  return last_task_ = &it->second;
}

// ---- the task queue ----------------------------------------------------------------------

Result<TaskRecord*> AllocatorAgent::add_record(const TaskRequest& request) {
  if (find_zone(request.zone) == nullptr) {
    return fail(Errc::NotFound, fmt::format("zone {}: no such zone", request.zone));
  }
  TaskId id = request.id.value_or(next_task_id_);
  if (tasks_.count(id) != 0) {
    return fail(Errc::Invalid, fmt::format("task {}: a task with this id exists", id));
  }
  next_task_id_ = std::max(next_task_id_, id + 1);
  TaskRecord r;
  r.task.id = id;
  r.task.zone = request.zone;
  r.task.deadline = request.deadline;
  r.task.priority = request.priority;
  r.task.origin = request.origin;
  r.task.arrival = ++arrivals_;
  r.task.state = TaskState::Queued;
  r.submitted = executor_.now();
  r.note = request.note;
  r.requested = request.robot;
  r.task.interruptible = request.interruptible;
  return &tasks_.emplace(id, std::move(r)).first->second;
}

Result<TaskRecord> AllocatorAgent::submit(const TaskRequest& request) {
  auto r = add_record(request);
  if (!r) return std::unexpected(r.error());
  rearm_reauctions();
  enqueue((*r)->task.id);
  notify_task(**r);
  return **r;
}

Result<TaskRecord> AllocatorAgent::restore(const TaskRecord& saved) {
  const Task& t = saved.task;
  auto added = add_record({t.zone, t.deadline, t.priority, t.origin, t.id, saved.note,
                           saved.requested, t.interruptible});
  if (!added) return std::unexpected(added.error());
  TaskRecord& r = **added;
  r.submitted = saved.submitted;
  r.auctions = saved.auctions;
  r.suspensions = saved.suspensions;
  r.swept = saved.swept;
  bool held = saved.robot && (t.state == TaskState::Allocated || t.state == TaskState::Running ||
                              t.state == TaskState::Suspended);
  if (!held) {
    rearm_reauctions();
    enqueue(t.id);
    notify_task(r);
    return r;
  }
  // Its robot may be cleaning it now: only that robot's state may decide what happens next.
  r.robot = saved.robot;
  r.manager = saved.manager;
  r.started = saved.started;
  r.task.state = t.state;
  if (RobotAgent* a = agent(*r.robot)) {
    a->adopt(t.id, t.state == TaskState::Running);
  } else {
    awaiting_robot_[*r.robot].push_back(t.id);
    if (adoption_timer_ == 0) {
      adoption_timer_ =
          executor_.schedule_after(config_.agent.lost_run_hold, [this, alive = alive_] {
            if (*alive) expire_adoptions();
          });
    }
  }
  notify_task(r);
  return r;
}

// A robot that was never found again: its runs are presumed over, its tasks go to the auction.
void AllocatorAgent::expire_adoptions() {
  adoption_timer_ = 0;
  auto waiting = std::move(awaiting_robot_);
  awaiting_robot_.clear();
  for (const auto& [robot, ids] : waiting) {
    for (TaskId id : ids)
      task_finished(id, robot, false,
                    fmt::format("robot {} was not found after the restart", robot));
  }
}

void AllocatorAgent::enqueue(TaskId id) {
  queue_.insert(id);
  schedule_pump();
}

void AllocatorAgent::schedule_pump() {
  if (pump_scheduled_) return;
  pump_scheduled_ = true;
  executor_.post([this, alive = alive_] {
    if (!*alive) return;
    pump_scheduled_ = false;
    pump();
  });
}

void AllocatorAgent::park(TaskId id) {
  parked_.insert(id);
  if (parked_timer_ != 0) return;
  parked_timer_ = executor_.schedule_after(config_.parked_retry, [this, alive = alive_] {
    if (!*alive) return;
    parked_timer_ = 0;
    unpark_all();
  });
}

void AllocatorAgent::unpark_all() {
  if (parked_.empty()) return;
  for (TaskId id : parked_)
    queue_.insert(id);
  parked_.clear();
  schedule_pump();
}

// One auction at a time, in queue order, so each bid sees the previous awards.
void AllocatorAgent::pump() {
  if (auctioning_ || agents_.empty()) return;
  if (queue_.empty()) {
    if (!start_reoffer()) start_reauction();
    return;
  }
  TaskId id = *queue_.begin();
  queue_.erase(queue_.begin());
  TaskRecord& r = tasks_.at(id);
  if (!r.manager || agent(*r.manager) == nullptr) {
    r.manager = participants_[random() % participants_.size()];
  }
  auctioning_ = id;
  ++r.auctions;
  set_state(r, TaskState::Announced);
  agent(*r.manager)->announce(id, next_auction_++);
}

// ---- offering again what would be late ---------------------------------------------------

// Auctions a task its robot holds again; close_reauction decides whether it moves.
void AllocatorAgent::reannounce(TaskRecord& r) {
  reauction_holder_ = r.robot;
  auctioning_ = r.task.id;
  ++r.auctions;
  agent(*r.manager)->announce(r.task.id, next_auction_++);
}

// An allocated or suspended task its robot would finish after its deadline is offered again;
// it moves only to a robot that bids strictly less (close_reauction), so nothing moves for
// nothing. Every strategy does this: a free robot must not stand idle beside a late task.
void AllocatorAgent::offer_at_risk(std::optional<TaskId> only) {
  for (const auto& [id, r] : tasks_) {
    if (only && id != *only) continue;
    if (r.task.state != TaskState::Allocated && r.task.state != TaskState::Suspended) continue;
    RobotAgent* holder = r.robot ? agent(*r.robot) : nullptr;
    if (holder != nullptr && holder->late_here(id)) reoffer_.insert(id);
  }
  if (!reoffer_.empty()) schedule_pump();
}

bool AllocatorAgent::start_reoffer() {
  while (!reoffer_.empty()) {
    TaskRecord& r = tasks_.at(*reoffer_.begin());
    reoffer_.erase(reoffer_.begin());
    bool held = r.task.state == TaskState::Allocated || r.task.state == TaskState::Suspended;
    if (!held || !r.robot || !r.manager || agent(*r.robot) == nullptr ||
        agent(*r.manager) == nullptr) {
      continue;
    }
    reannounce(r);
    return true;
  }
  return false;
}

void AllocatorAgent::auction_closed(AuctionRecord record) {
  TaskId id = record.task;
  bool reauction = reauction_holder_ && auctioning_ == id;
  if (auctioning_ == id) auctioning_.reset();
  auto it = tasks_.find(id);
  if (reauction) {
    if (it != tasks_.end()) close_reauction(record, it->second);
    reauction_holder_.reset();
  } else if (it != tasks_.end() && !is_final(it->second.task.state)) {
    TaskRecord& r = it->second;
    if (record.winner) {
      r.robot = record.winner;
      set_state(r, TaskState::Allocated);
    } else {
      r.robot.reset();
      park(id);  // stays queued; announced again when a robot becomes available
      set_state(r, TaskState::Queued);
    }
  }
  for (FleetObserver* o : observers_)
    o->on_auction_closed(record);
  auction_log_.push_back(std::move(record));
  while (auction_log_.size() > config_.auction_log_size)
    auction_log_.pop_front();
  schedule_pump();
}

void AllocatorAgent::task_started(TaskId task, RobotId robot) {
  auto it = tasks_.find(task);
  if (it == tasks_.end() || is_final(it->second.task.state) || it->second.robot != robot) return;
  // A resumed task keeps the time its cleaning first began (the hygiene record's start).
  if (it->second.task.state != TaskState::Suspended || !it->second.started) {
    it->second.started = executor_.now();
  }
  set_state(it->second, TaskState::Running);
}

void AllocatorAgent::task_suspended(TaskId task, RobotId robot, int32_t swept) {
  auto it = tasks_.find(task);
  if (it == tasks_.end() || is_final(it->second.task.state) || it->second.robot != robot) return;
  TaskRecord& r = it->second;
  ++r.suspensions;
  r.swept = std::max(r.swept, swept);
  set_state(r, TaskState::Suspended);
  rearm_reauctions();
  offer_at_risk(task);  // better for its deadline elsewhere: it goes back to auction
}

void AllocatorAgent::task_finished(TaskId task, RobotId robot, bool done,
                                   const std::string& reason) {
  auto it = tasks_.find(task);
  // A report from a robot that no longer holds the task (it was re-auctioned) changes nothing:
  // no task is done twice.
  if (it == tasks_.end() || is_final(it->second.task.state) || it->second.robot != robot) return;
  TaskRecord& r = it->second;
  rearm_reauctions();
  if (done) {
    handbacks_.erase(task);
    r.finished = executor_.now();
    set_state(r, TaskState::Done);
    unpark_all();  // a robot is free again
    if (RobotAgent* a = agent(robot); a != nullptr && a->task_count() == 0) offer_at_risk();
    return;
  }
  r.robot.reset();
  r.started.reset();
  r.swept = 0;  // handed back: cleaned again from the start, the safe side
  r.note = reason;
  int32_t n = ++handbacks_[task];
  if (n > config_.max_handbacks) {
    handbacks_.erase(task);
    r.finished = executor_.now();
    r.note = fmt::format("handed back {} times; the last time: {}", n, reason);
    set_state(r, TaskState::Failed);
    return;
  }
  set_state(r, TaskState::Queued);
  if (n == 1) {
    enqueue(task);
    return;
  }
  Duration wait = std::min<Duration>(std::chrono::seconds(1) * (int64_t(1) << std::min(n - 2, 6)),
                                     std::chrono::seconds(60));
  executor_.schedule_after(wait, [this, task, alive = alive_] {
    if (!*alive) return;
    auto found = tasks_.find(task);
    if (found != tasks_.end() && found->second.task.state == TaskState::Queued) enqueue(task);
  });
}

Result<void> AllocatorAgent::cancel(TaskId id) {
  auto it = tasks_.find(id);
  if (it == tasks_.end()) return fail(Errc::NotFound, fmt::format("task {}: no such task", id));
  TaskRecord& r = it->second;
  if (is_final(r.task.state)) {
    return fail(Errc::Rejected, fmt::format("task {}: already {}", id, to_string(r.task.state)));
  }
  queue_.erase(id);
  parked_.erase(id);
  if (r.robot) {
    if (RobotAgent* a = agent(*r.robot)) a->withdraw(id);
  }
  handbacks_.erase(id);
  r.finished = executor_.now();
  set_state(r, TaskState::Cancelled);
  return {};
}

Result<TaskRecord> AllocatorAgent::set_interruptible(TaskId id, bool interruptible) {
  auto it = tasks_.find(id);
  if (it == tasks_.end()) return fail(Errc::NotFound, fmt::format("task {}: no such task", id));
  TaskRecord& r = it->second;
  if (is_final(r.task.state)) {
    return fail(Errc::Rejected, fmt::format("task {}: already {}", id, to_string(r.task.state)));
  }
  r.task.interruptible = interruptible;
  notify_task(r);
  return r;
}

Result<TaskRecord> AllocatorAgent::update_task(TaskId id, std::optional<int32_t> priority,
                                               std::optional<TimePoint> deadline) {
  auto it = tasks_.find(id);
  if (it == tasks_.end()) return fail(Errc::NotFound, fmt::format("task {}: no such task", id));
  TaskRecord& r = it->second;
  switch (r.task.state) {
    case TaskState::Queued:
    case TaskState::Allocated:
      break;
    case TaskState::Announced:
      return fail(Errc::Rejected,
                  fmt::format("task {}: its auction is open; try again in a moment", id));
    default:
      return fail(Errc::Rejected, fmt::format("task {}: already {}; only a task that has not "
                                              "started can be changed",
                                              id, to_string(r.task.state)));
  }
  if (r.task.state == TaskState::Allocated && r.robot) {
    RobotAgent* a = agent(*r.robot);
    if (a != nullptr && !a->release(id)) {
      return fail(Errc::Rejected, fmt::format("task {}: robot {} is starting it", id, *r.robot));
    }
    robot_changed(*r.robot);
    r.robot.reset();
  }
  // The queue is ordered by priority and deadline: out before the change, in after it.
  queue_.erase(id);
  parked_.erase(id);
  if (priority) r.task.priority = *priority;
  if (deadline) r.task.deadline = *deadline;
  set_state(r, TaskState::Queued);
  rearm_reauctions();
  enqueue(id);
  return r;
}

void AllocatorAgent::forget(TaskId id) {
  auto it = tasks_.find(id);
  if (it == tasks_.end() || !is_final(it->second.task.state)) return;
  queue_.erase(id);
  parked_.erase(id);
  reoffer_.erase(id);
  handbacks_.erase(id);
  if (last_task_ == &it->second) last_task_ = nullptr;
  tasks_.erase(it);
}

void AllocatorAgent::set_state(TaskRecord& r, TaskState state) {
  r.task.state = state;
  notify_task(r);
}

void AllocatorAgent::notify_task(const TaskRecord& r) {
  for (FleetObserver* o : observers_)
    o->on_task_changed(r);
}

// ---- robots ------------------------------------------------------------------------------

void AllocatorAgent::on_message(const Message& m) {
  if (m.performative == Performative::RobotOnline) {
    rearm_reauctions();
    unpark_all();
    offer_at_risk();  // a robot back in service (or online, or its bin emptied) is free
  } else if (m.performative == Performative::RobotOffline) {
    rearm_reauctions();
    robot_changed(m.sender);  // its agent is now `unallocated`; its tasks were handed back
  }
}

void AllocatorAgent::robot_changed(RobotId robot) {
  if (observers_.empty()) return;
  RobotAgent* a = agent(robot);
  if (a == nullptr) return;
  RobotView v = a->view();
  for (FleetObserver* o : observers_)
    o->on_robot_changed(v);
}

// ---- queries -----------------------------------------------------------------------------

std::vector<TaskRecord> AllocatorAgent::tasks() const {
  std::vector<TaskRecord> out;
  out.reserve(tasks_.size());
  for (const auto& [id, r] : tasks_)
    out.push_back(r);
  std::sort(out.begin(), out.end(),
            [](const TaskRecord& a, const TaskRecord& b) { return a.task.id < b.task.id; });
  return out;
}

std::optional<TaskRecord> AllocatorAgent::task(TaskId id) const {
  const TaskRecord* r = find_task(id);
  return r ? std::optional(*r) : std::nullopt;
}

std::vector<RobotView> AllocatorAgent::robots() const {
  std::vector<RobotView> out;
  for (const auto& [id, a] : agents_)
    out.push_back(a->view());
  return out;
}

FleetCounts AllocatorAgent::counts() const {
  FleetCounts c;
  c.robots = agents_.size();
  for (const auto& [id, a] : agents_)
    c.online += a->online() ? 1 : 0;
  for (const auto& [id, r] : tasks_) {
    if (!is_final(r.task.state)) ++c.open_tasks[r.task.state];
  }
  return c;
}

void AllocatorAgent::command_robot(RobotId robot, RobotCommand command, const std::string& actor,
                                   std::function<void(Result<void>)> done) {
  RobotAgent* a = agent(robot);
  if (a == nullptr) {
    executor_.post([robot, done = std::move(done)] {
      done(fail(Errc::NotFound, fmt::format("robot {}: no such robot", robot)));
    });
    return;
  }
  a->command(command, actor, std::move(done));
}

void AllocatorAgent::keep_out_of_service(RobotId robot, const std::string& actor) {
  if (RobotAgent* a = agent(robot))
    return a->command(RobotCommand::OutOfService, actor, [](auto) {});
  kept_out_of_service_[robot] = actor;
}

std::vector<Zone> AllocatorAgent::zones() const {
  std::vector<Zone> out;
  for (const auto& [id, z] : zones_)
    out.push_back(z);
  return out;
}

Result<void> AllocatorAgent::add_zone(const Zone& zone) {
  if (config_.grid != nullptr) {
    if (auto ok = validate_zone(zone, *config_.grid); !ok) return ok;
  } else if (zone.rect.area() == 0) {
    return fail(Errc::Invalid, fmt::format("zone {} is empty", zone.id));
  }
  zones_[zone.id] = zone;
  for (FleetObserver* o : observers_)
    o->on_zones_changed();
  return {};
}

Result<void> AllocatorAgent::remove_zone(ZoneId id) {
  if (zones_.count(id) == 0) return fail(Errc::NotFound, fmt::format("zone {}: no such zone", id));
  for (const auto& [tid, r] : tasks_) {
    if (r.task.zone == id && !is_final(r.task.state)) {
      return fail(Errc::Rejected,
                  fmt::format("zone {}: task {} is still {}", id, tid, to_string(r.task.state)));
    }
  }
  if (last_zone_ != nullptr && last_zone_->id == id) last_zone_ = nullptr;
  zones_.erase(id);
  for (FleetObserver* o : observers_)
    o->on_zones_changed();
  return {};
}

std::vector<AuctionRecord> AllocatorAgent::recent_auctions(size_t limit) const {
  size_t n = std::min(limit, auction_log_.size());
  return {auction_log_.end() - std::ptrdiff_t(n), auction_log_.end()};
}

void AllocatorAgent::add_observer(FleetObserver* observer) {
  observers_.push_back(observer);
}

void AllocatorAgent::remove_observer(FleetObserver* observer) {
  observers_.erase(std::remove(observers_.begin(), observers_.end(), observer), observers_.end());
}

}  // namespace roboclean
