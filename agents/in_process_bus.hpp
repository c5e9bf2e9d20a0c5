// The Bus inside one process: a FIFO drained on the executor, so a send never re-enters the
// sender and many messages cost one executor wake-up.
#pragma once

#include <deque>
#include <functional>
#include <map>

#include "agents/bus.hpp"
#include "agents/executor.hpp"

namespace roboclean {

class InProcessBus final : public Bus {
 public:
  explicit InProcessBus(Executor& executor) : executor_(executor) {}

  void subscribe(AgentId agent, Handler handler) override;
  void unsubscribe(AgentId agent) override;
  void send(Message message) override;

  // Test hook: drop a message (a lost reply, a silent agent) when it returns true.
  void set_filter(std::function<bool(const Message&)> drop) { drop_ = std::move(drop); }
  uint64_t delivered() const { return delivered_; }

 private:
  void drain();

  Executor& executor_;
  std::map<AgentId, Handler> inboxes_;  // ordered: broadcasts reach robots by ascending id
  std::deque<Message> queue_;
  bool draining_scheduled_ = false;
  std::function<bool(const Message&)> drop_;
  uint64_t delivered_ = 0;
};

}  // namespace roboclean
