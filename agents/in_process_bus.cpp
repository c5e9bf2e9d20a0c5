#include "agents/in_process_bus.hpp"

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <vector>

namespace roboclean {

const char* to_string(Performative p) {
  switch (p) {
    case Performative::Cfp:
      return "cfp";
    case Performative::Propose:
      return "propose";
    case Performative::Refuse:
      return "refuse";
    case Performative::AcceptProposal:
      return "accept-proposal";
    case Performative::RejectProposal:
      return "reject-proposal";
    case Performative::InformDone:
      return "inform-done";
    case Performative::Failure:
      return "failure";
    case Performative::RobotOnline:
      return "robot-online";
    case Performative::RobotOffline:
      return "robot-offline";
    case Performative::CfpExchange:
      return "cfp-exchange";
    case Performative::ProposeExchange:
      return "propose-exchange";
  }
  return "?";
}

namespace {
auto find_inbox(std::vector<std::pair<AgentId, Bus::Handler>>& inboxes, AgentId agent) {
  if (agent >= 0 && size_t(agent) < inboxes.size() && inboxes[size_t(agent)].first == agent) {
    return inboxes.begin() + agent;
  }
  return std::lower_bound(inboxes.begin(), inboxes.end(), agent,
                          [](const auto& inbox, AgentId id) { return inbox.first < id; });
}
}  // namespace

void InProcessBus::subscribe(AgentId agent, Handler handler) {
  ++generation_;
  auto it = find_inbox(inboxes_, agent);
  if (it != inboxes_.end() && it->first == agent) {
    it->second = std::move(handler);
  } else {
    inboxes_.insert(it, {agent, std::move(handler)});
  }
}

void InProcessBus::unsubscribe(AgentId agent) {
  ++generation_;
  auto it = find_inbox(inboxes_, agent);
  if (it != inboxes_.end() && it->first == agent) inboxes_.erase(it);
}

void InProcessBus::send(Message message) {
  if (drop_ && drop_(message)) return;
  queue_.push_back(std::move(message));
  schedule_drain();
}

void InProcessBus::schedule_drain() {
  if (draining_scheduled_) return;
  draining_scheduled_ = true;
  executor_.post([this] { drain(); });
}

void InProcessBus::drain() {
  draining_scheduled_ = false;
  // A handler that runs the executor itself must not swap the buffer being walked; the outer
  // pass delivers what it queued.
  if (draining_) return;
  draining_ = true;
  // Messages sent while draining join the same pass, still in order: each round delivers what
  // was queued, by reference, while the handlers' sends fill the other buffer.
  while (!queue_.empty()) {
    delivering_.swap(queue_);
    size_t next = 0;
    try {
      while (next < delivering_.size())
        deliver(delivering_[next++]);
    } catch (...) {
      // The executor reports the handler's failure; what was not delivered yet goes first next.
      queue_.insert(queue_.begin(), std::make_move_iterator(delivering_.begin() + ptrdiff_t(next)),
                    std::make_move_iterator(delivering_.end()));
      delivering_.clear();
      draining_ = false;
      if (!queue_.empty()) schedule_drain();
      throw;
    }
    delivering_.clear();
  }
  draining_ = false;
}

void InProcessBus::deliver(const Message& m) {
  if (m.receiver != kEveryRobotAgent) {
    if (auto it = find_inbox(inboxes_, m.receiver);
        it != inboxes_.end() && it->first == m.receiver) {
      ++delivered_;
      it->second(m);
    }
    return;
  }
  // A handler may subscribe or unsubscribe agents; then the walk resumes after the last id
  // served rather than at a position that moved.
  auto after = [this](AgentId last) {
    return size_t(std::upper_bound(inboxes_.begin(), inboxes_.end(), last,
                                   [](AgentId id, const auto& inbox) { return id < inbox.first; }) -
                  inboxes_.begin());
  };
  size_t i = after(kAllocatorAgent);
  while (i < inboxes_.size()) {
    AgentId last = inboxes_[i].first;
    uint64_t generation = generation_;
    ++delivered_;
    inboxes_[i].second(m);
    i = generation == generation_ ? i + 1 : after(last);
  }
}

}  // namespace roboclean
