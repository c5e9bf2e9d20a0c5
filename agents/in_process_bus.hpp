// The Bus inside one process: a FIFO drained on the executor, so a send never re-enters the
// sender and many messages cost one executor wake-up.
#pragma once

#include <functional>
#include <utility>
#include <vector>

#include "agents/bus.hpp"
#include "base/executor.hpp"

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
  void schedule_drain();
  void drain();
  void deliver(const Message& m);

  Executor& executor_;
  // Sorted by id: broadcasts reach robots by ascending id. A vector, because a broadcast walks
  // every inbox and subscriptions change rarely; with ids 0..N the inbox of id i is at i.
  std::vector<std::pair<AgentId, Handler>> inboxes_;
  uint64_t generation_ = 0;  // bumps on every (un)subscribe
  // Two buffers that keep their storage (queued, being delivered): a steady stream of messages
  // allocates nothing.
  std::vector<Message> queue_;
  std::vector<Message> delivering_;
  bool draining_scheduled_ = false;
  bool draining_ = false;
  std::function<bool(const Message&)> drop_;
  uint64_t delivered_ = 0;
};

}  // namespace roboclean
