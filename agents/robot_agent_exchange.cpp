// Recontracting by exchange (docs/allocation.md): a task moves to another robot only when that
// robot bids strictly less for it, so an assignment where every robot is the cheapest for each
// of its tasks alone can still be far from the best one; two tasks swapped between two robots
// can do better. The manager of a task asks every robot at once: the holder prices its plan
// with each candidate in place of the task, each candidate's robot its plan with the task in
// place of the candidate, and the swap that leaves the later of the two robots' plans earliest
// wins, if it beats the two plans as they are by kMinExchangeGain. Prices are whole-plan costs
// (BidStrategy::plan_cost), one scale per robot, so a swap cannot be undone by a later one
// unless the plans themselves change.
#include <algorithm>
#include <iterator>

#include "agents/robot_agent.hpp"

namespace roboclean {
namespace {

// A swap must make the later of the two plans end this much sooner. When work is late, every plan
// cost is mostly lateness and moves by a hair at every arrival and every second; without a margin
// tasks would be swapped to and fro for gains of a few steps in hours, each swap an auction for
// every robot and an event for every dashboard. Chosen on the dev seeds (docs/allocation.md),
// where 0 and 1 % gave the same figure.
constexpr double kMinExchangeGain = 0.01;

}  // namespace

void RobotAgent::announce_exchange(TaskId task, uint64_t auction_id, RobotId holder,
                                   std::vector<TaskId> candidates) {
  Auction& a = open_auction(task, auction_id);
  a.holder = holder;
  a.held.assign(candidates.size(), {});
  a.taken.assign(candidates.size(), {});
  a.takers.assign(candidates.size(), 0);
  a.candidates = candidates;
  Message cfp = auction_message(Performative::CfpExchange, auction_id, task, kEveryRobotAgent);
  cfp.candidates = std::move(candidates);
  bus_.send(std::move(cfp));
}

// What this robot's plan would cost with `without` off its list and `task` in its
// allocation-order place (the strategy's plan cost: one scale for all of its tasks).
std::optional<double> RobotAgent::price(const TaskRecord& task, std::optional<TaskId> without) {
  if (task.requested && *task.requested != info_.id) return std::nullopt;
  const Zone* zone = host_.find_zone(task.task.zone);
  if (zone == nullptr) return std::nullopt;
  auto estimate = backend_.estimate(info_.id, *zone);
  if (!estimate) return std::nullopt;
  BidContext c = bid_context(task.task, *estimate);
  std::vector<QueuedWork> rest;
  std::copy_if(
      c.queue->begin(), c.queue->end(), std::back_inserter(rest),
      [&](const QueuedWork& q) { return q.task.id != task.task.id && q.task.id != without; });
  c.queue = &rest;
  return strategy_.plan_cost(c);
}

void RobotAgent::on_cfp_exchange(const Message& m) {
  Message reply = auction_message(Performative::ProposeExchange, m.conversation, m.task, m.sender);
  const TaskRecord* offered = host_.find_task(m.task);
  bool holder = offered != nullptr && offered->robot == info_.id && releasable(m.task);
  auto mine = [this](TaskId t) {
    return std::find(tasks_.begin(), tasks_.end(), t) != tasks_.end();
  };
  // Most robots hold none of the candidates: they answer at once, from their own short list.
  bool part = holder || std::any_of(m.candidates.begin(), m.candidates.end(), mine);
  if (offered != nullptr && part && available()) {
    // The plan as it is costs the same whichever of its tasks it is priced with.
    std::optional<std::optional<double>> now;
    for (size_t i = 0; i < m.candidates.size(); ++i) {
      bool own = mine(m.candidates[i]);
      if (holder == own || (own && !releasable(m.candidates[i]))) continue;
      const TaskRecord* other = host_.find_task(m.candidates[i]);
      if (other == nullptr) continue;
      if (!now) now = price(holder ? *offered : *other, std::nullopt);
      ExchangePrice p{*now, holder ? price(*other, m.task) : price(*offered, other->task.id)};
      // Only robots that take part answer with prices (an empty list is "none").
      if (reply.exchange.empty()) reply.exchange.resize(m.candidates.size());
      reply.exchange[i] = p;
    }
  }
  bus_.send(std::move(reply));
}

void RobotAgent::add_exchange_prices(Auction& a, const Message& m) {
  if (m.exchange.size() != a.candidates.size()) return;  // "none", or not this call's
  for (size_t i = 0; i < m.exchange.size(); ++i) {
    const ExchangePrice& p = m.exchange[i];
    if (!p.now || !p.swapped) continue;
    if (m.sender == a.holder) {
      a.held[i] = p;
    } else if (a.takers[i] == 0) {
      a.takers[i] = m.sender;
      a.taken[i] = p;
    }
  }
}

void RobotAgent::close_exchange(Auction a) {
  AuctionRecord record = record_of(a);
  record.held_by = a.holder;
  record.winner = a.holder;
  std::optional<size_t> best;
  double best_after = 0;
  for (size_t i = 0; i < a.candidates.size(); ++i) {
    const ExchangePrice& h = a.held[i];
    const ExchangePrice& t = a.taken[i];
    if (!h.now || !h.swapped || !t.now || !t.swapped) continue;
    double before = std::max(*h.now, *t.now);
    double after = std::max(*h.swapped, *t.swapped);
    if (after < before * (1.0 - kMinExchangeGain) && (!best || after < best_after)) {
      best = i;
      best_after = after;
    }
  }
  if (best) {
    record.winner = a.takers[*best];
    record.exchanged_for = a.candidates[*best];
    record.bids = {{a.holder, a.held[*best].swapped}, {*record.winner, a.taken[*best].swapped}};
    // The allocator records both awards (or neither) before these arrive; an accept for a
    // swap it did not carry out is void, as after a re-auction.
    bus_.send(auction_message(Performative::AcceptProposal, a.id, a.task, *record.winner));
    bus_.send(auction_message(Performative::AcceptProposal, a.id, *record.exchanged_for, a.holder));
  }
  host_.auction_closed(std::move(record));
}

}  // namespace roboclean
