// The manager role of a robot agent (paper 2.2): it announces the tasks it manages, collects the
// bids until every robot agent has answered or the bid timeout, and awards the lowest.
#include <algorithm>
#include <utility>

#include "agents/robot_agent.hpp"

namespace roboclean {

RobotAgent::Auction& RobotAgent::open_auction(TaskId task, uint64_t auction_id) {
  Auction a;
  a.id = auction_id;
  a.task = task;
  a.expected = host_.participants();
  a.bids.assign(a.expected.size(), std::nullopt);
  a.replied.assign(a.expected.size(), 0);
  a.opened = executor_.now();
  a.timer = executor_.schedule_after(config_.bid_timeout, [this, auction_id, alive = alive_] {
    if (*alive) close_auction(auction_id);
  });
  return auctions_.emplace(auction_id, std::move(a)).first->second;
}

// A message from this agent about `task` in auction `auction_id`: a call, a bid or an award.
Message RobotAgent::auction_message(Performative performative, uint64_t auction_id, TaskId task,
                                    AgentId receiver) const {
  Message m;
  m.performative = performative;
  m.sender = info_.id;
  m.receiver = receiver;
  m.conversation = auction_id;
  m.task = task;
  if (performative == Performative::Cfp || performative == Performative::CfpExchange) {
    m.reply_by = executor_.now() + config_.bid_timeout;
  }
  return m;
}

// What the auction log keeps of a closed auction, before its outcome.
AuctionRecord RobotAgent::record_of(const Auction& a) const {
  AuctionRecord record;
  record.id = a.id;
  record.task = a.task;
  record.manager = info_.id;
  record.opened = a.opened;
  record.closed = executor_.now();
  return record;
}

void RobotAgent::announce(TaskId task, uint64_t auction_id) {
  open_auction(task, auction_id);
  Message cfp = auction_message(Performative::Cfp, auction_id, task, kEveryRobotAgent);
  if (const TaskRecord* r = host_.find_task(task)) cfp.priority = r->task.priority;
  bus_.send(std::move(cfp));
}

void RobotAgent::on_reply(const Message& m) {
  auto it = auctions_.find(m.conversation);
  if (it == auctions_.end()) return;  // late reply to a closed auction: a refusal already
  Auction& a = it->second;
  // Robot ids are usually 1..N, so the sender's slot is found at once; otherwise search.
  size_t i = size_t(m.sender - 1);
  if (m.sender < 1 || i >= a.expected.size() || a.expected[i] != m.sender) {
    auto pos = std::lower_bound(a.expected.begin(), a.expected.end(), m.sender);
    if (pos == a.expected.end() || *pos != m.sender) return;
    i = size_t(pos - a.expected.begin());
  }
  if (a.replied[i] != 0) return;  // a duplicate reply changes nothing
  a.replied[i] = 1;
  if (m.performative == Performative::Propose) a.bids[i] = m.value;
  if (m.performative == Performative::ProposeExchange) add_exchange_prices(a, m);
  if (++a.reply_count == a.expected.size()) close_auction(a.id);
}

void RobotAgent::close_auction(uint64_t auction_id) {
  auto it = auctions_.find(auction_id);
  if (it == auctions_.end()) return;
  Auction a = std::move(it->second);
  auctions_.erase(it);
  executor_.cancel(a.timer);
  if (!a.candidates.empty()) {
    close_exchange(std::move(a));
    return;
  }

  AuctionRecord record = record_of(a);
  std::vector<RobotId> best;
  double best_value = 0;
  record.bids.reserve(a.expected.size());
  for (size_t i = 0; i < a.expected.size(); ++i) {
    RobotId robot = a.expected[i];
    std::optional<double> value = a.bids[i];
    record.bids.push_back({robot, value});
    if (!value) continue;
    if (best.empty() || *value < best_value) {
      best = {robot};
      best_value = *value;
    } else if (*value == best_value) {
      best.push_back(robot);
    }
  }
  const TaskRecord* task = host_.find_task(a.task);
  bool open = task != nullptr && !is_final(task->task.state);
  if (open && !best.empty()) {
    // `expected` is in ascending id order, so best[0] is the lowest id among equal bids.
    record.winner = config_.tie_break == TieBreak::Random && best.size() > 1
                        ? best[host_.random() % best.size()]
                        : best.front();
  }
  // One accept-proposal to the winner and one reject-proposal addressed to every robot agent:
  // each bidder other than the winner reads it as its rejection.
  if (record.winner) {
    bus_.send(auction_message(Performative::AcceptProposal, a.id, a.task, *record.winner));
  }
  Message reject = auction_message(Performative::RejectProposal, a.id, a.task, kEveryRobotAgent);
  reject.value = record.winner.value_or(0);  // the winner, who ignores it
  bus_.send(std::move(reject));
  host_.auction_closed(std::move(record));
}

}  // namespace roboclean
