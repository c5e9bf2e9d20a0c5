#include "agents/in_process_bus.hpp"

#include <algorithm>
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
  }
  return "?";
}

namespace {
auto find_inbox(std::vector<std::pair<AgentId, Bus::Handler>>& inboxes, AgentId agent) {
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
  if (!draining_scheduled_) {
    draining_scheduled_ = true;
    executor_.post([this] { drain(); });
  }
}

void InProcessBus::drain() {
  draining_scheduled_ = false;
  // Messages sent while draining join the same pass, still in order.
  while (!queue_.empty()) {
    Message m = std::move(queue_.front());
    queue_.pop_front();
    if (m.receiver == kEveryRobotAgent) {
      // A handler may subscribe or unsubscribe agents; then the walk resumes after the last id
      // served rather than at a position that moved.
      AgentId last = kAllocatorAgent;
      size_t i =
          size_t(std::upper_bound(inboxes_.begin(), inboxes_.end(), last,
                                  [](AgentId id, const auto& inbox) { return id < inbox.first; }) -
                 inboxes_.begin());
      while (i < inboxes_.size()) {
        last = inboxes_[i].first;
        uint64_t generation = generation_;
        ++delivered_;
        inboxes_[i].second(m);
        if (generation == generation_) {
          ++i;
        } else {
          i = size_t(
              std::upper_bound(inboxes_.begin(), inboxes_.end(), last,
                               [](AgentId id, const auto& inbox) { return id < inbox.first; }) -
              inboxes_.begin());
        }
      }
    } else if (auto it = find_inbox(inboxes_, m.receiver);
               it != inboxes_.end() && it->first == m.receiver) {
      ++delivered_;
      it->second(m);
    }
  }
}

}  // namespace roboclean
