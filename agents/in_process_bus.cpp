#include "agents/in_process_bus.hpp"

#include <vector>

namespace roboclean {

const char* to_string(Performative p) {
  switch (p) {
    case Performative::Cfp: return "cfp";
    case Performative::Propose: return "propose";
    case Performative::Refuse: return "refuse";
    case Performative::AcceptProposal: return "accept-proposal";
    case Performative::RejectProposal: return "reject-proposal";
    case Performative::InformDone: return "inform-done";
    case Performative::Failure: return "failure";
    case Performative::RobotOnline: return "robot-online";
    case Performative::RobotOffline: return "robot-offline";
  }
  return "?";
}

void InProcessBus::subscribe(AgentId agent, Handler handler) {
  inboxes_[agent] = std::move(handler);
}

void InProcessBus::unsubscribe(AgentId agent) { inboxes_.erase(agent); }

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
      for (auto it = inboxes_.upper_bound(kAllocatorAgent); it != inboxes_.end();) {
        auto handler_it = it++;  // the handler may unsubscribe itself
        ++delivered_;
        handler_it->second(m);
      }
    } else if (auto it = inboxes_.find(m.receiver); it != inboxes_.end()) {
      ++delivered_;
      it->second(m);
    }
  }
}

}  // namespace roboclean
