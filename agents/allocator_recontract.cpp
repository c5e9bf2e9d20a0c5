// Recontracting (strategies that ask for it, docs/allocation.md): while no new task waits, the
// allocator offers the tasks it has given out again, one auction at a time, so that awards made
// before later work arrived can be undone. A round re-auctions each task once: a task moves to a
// robot that bids strictly less than its holder. When a round moves nothing, a round of
// exchanges follows: each task may swap with a task of another robot when the later of the two
// robots' plans ends sooner for it (robot_agent_exchange.cpp). Rounds go on while something
// changes, at most kMaxRounds that change.
#include <algorithm>

#include "agents/allocator_agent.hpp"

namespace roboclean {
namespace {

constexpr int32_t kMaxRounds = 4;
// How many tasks one exchange offers to swap with: each costs the holder one more price.
constexpr size_t kExchangeCandidates = 32;

bool is_held(const Task& t) {
  return t.state == TaskState::Allocated || t.state == TaskState::Suspended;
}

}  // namespace

// Something changed (new work, a task done or handed back, a robot came or went): the awards
// made so far may no longer be the best ones.
void AllocatorAgent::rearm_reauctions() {
  if (!strategy_->recontracts()) return;
  reauctions_armed_ = true;
  reauction_rounds_ = 0;
  reauction_moved_ = false;
  exchange_round_ = false;
  reauctioned_.clear();
  begin_settling();
  schedule_pump();
}

// Whether a held task may take part in this round: a suspended task may move (a free robot can
// resume it sooner than its holder), but it swaps with nothing, nor does urgent work (it has its
// own bid) or a task asked of one robot.
bool AllocatorAgent::reauctionable(const TaskRecord& r) const {
  if (!is_held(r.task) || !r.robot || !r.manager) return false;
  if (agents_.count(*r.robot) == 0 || agents_.count(*r.manager) == 0) return false;
  if (!exchange_round_) return true;
  return r.task.state == TaskState::Allocated && !config_.agent.preempt.urgent(r.task) &&
         !r.requested;
}

// The tasks of other robots that `r` may swap with, first in queue order.
std::vector<TaskId> AllocatorAgent::exchange_candidates(const TaskRecord& r) const {
  std::vector<const TaskRecord*> found;
  for (const auto& [id, other] : tasks_) {
    if (other.robot != r.robot && reauctionable(other)) found.push_back(&other);
  }
  size_t n = std::min(found.size(), kExchangeCandidates);
  std::partial_sort(found.begin(), found.begin() + std::ptrdiff_t(n), found.end(),
                    [](auto* a, auto* b) { return allocated_before(a->task, b->task); });
  std::vector<TaskId> ids;
  for (size_t i = 0; i < n; ++i)
    ids.push_back(found[i]->task.id);
  return ids;
}

// Re-announces (or offers for exchange) the first held task, in queue order, not yet offered
// in this round; between rounds decides whether another follows.
void AllocatorAgent::start_reauction() {
  while (reauctions_armed_) {
    const TaskRecord* next = nullptr;
    for (const auto& [id, r] : tasks_) {
      if (reauctioned_.count(id) != 0 || !reauctionable(r)) continue;
      if (next == nullptr || allocated_before(r.task, next->task)) next = &r;
    }
    if (next != nullptr) {
      TaskRecord& r = tasks_.at(next->task.id);
      reauctioned_.insert(r.task.id);
      if (!exchange_round_) {
        reannounce(r);
        return;
      }
      std::vector<TaskId> candidates = exchange_candidates(r);
      if (candidates.empty()) continue;
      reauction_holder_ = r.robot;
      auctioning_ = r.task.id;
      ++r.auctions;
      agent(*r.manager)
          ->announce_exchange(r.task.id, next_auction_++, *r.robot, std::move(candidates));
      return;
    }
    if (reauction_moved_) {
      if (++reauction_rounds_ >= kMaxRounds) break;
      exchange_round_ = false;  // what moved may let single tasks move again
    } else if (!exchange_round_) {
      exchange_round_ = true;
    } else {
      break;
    }
    reauction_moved_ = false;
    reauctioned_.clear();
  }
  reauctions_armed_ = false;
  end_settling();
}

// Routine work waits to start while the awards may still change, so that recontracting can move
// it; at most settle_limit, as a robot that does not answer makes every auction last the bid
// timeout. Urgent work never waits.
void AllocatorAgent::begin_settling() {
  if (!strategy_->recontracts() || settle_timer_ != 0) return;
  settle_timer_ = executor_.schedule_after(config_.settle_limit, [this, alive = alive_] {
    if (!*alive) return;
    settle_timer_ = 0;
    for (auto& [id, a] : agents_)
      a->start_if_free();
  });
}

void AllocatorAgent::end_settling() {
  if (settle_timer_ == 0) return;
  executor_.cancel(settle_timer_);
  settle_timer_ = 0;
  for (auto& [id, a] : agents_)
    a->start_if_free();
}

bool AllocatorAgent::settling() const {
  return settle_timer_ != 0;  // the limit's timer clears it when it fires
}

// The task moves only if it is still allocated to the same robot, another robot bid strictly
// less than that robot, and the holder can let it go (it has not started it meanwhile).
void AllocatorAgent::close_reauction(AuctionRecord& record, TaskRecord& r) {
  if (record.exchanged_for) {
    close_exchange(record, r);
    return;
  }
  RobotId holder = *reauction_holder_;
  record.held_by = holder;
  auto bid_of = [&](RobotId robot) -> std::optional<double> {
    for (const Bid& b : record.bids) {
      if (b.robot == robot) return b.value;
    }
    return std::nullopt;
  };
  std::optional<double> held_bid = bid_of(holder);
  std::optional<double> won = record.winner ? bid_of(*record.winner) : std::nullopt;
  bool better = won && record.winner != holder && (!held_bid || *won < *held_bid);
  bool same_holder = is_held(r.task) && r.robot == holder;
  RobotAgent* from = agent(holder);
  if (!better || !same_holder || from == nullptr || !from->release(r.task.id)) {
    // The log shows who holds the task after the auction.
    record.winner = same_holder ? std::optional(holder) : r.robot;
    return;
  }
  r.robot = record.winner;
  reauction_moved_ = true;
  notify_task(r);
  robot_changed(holder);
}

// A swap goes ahead only as a whole: both tasks still allocated to the robots that priced them
// and both robots able to let go (neither has started its task meanwhile). Otherwise nothing
// moves, and the log says so.
void AllocatorAgent::close_exchange(AuctionRecord& record, TaskRecord& r) {
  RobotId holder = *reauction_holder_;
  RobotId taker = *record.winner;
  auto other = tasks_.find(*record.exchanged_for);
  RobotAgent* from = agent(holder);
  RobotAgent* to = agent(taker);
  bool in_place = other != tasks_.end() && r.task.state == TaskState::Allocated &&
                  other->second.task.state == TaskState::Allocated && r.robot == holder &&
                  other->second.robot == taker && from != nullptr && to != nullptr &&
                  from->releasable(r.task.id) && to->releasable(other->first);
  if (!in_place) {
    record.winner = r.robot;
    record.exchanged_for.reset();
    return;
  }
  from->release(r.task.id);
  to->release(other->first);
  r.robot = taker;
  other->second.robot = holder;
  reauction_moved_ = true;
  notify_task(r);
  notify_task(other->second);
}

}  // namespace roboclean
