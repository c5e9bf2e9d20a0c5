// The in-process bus: send order, broadcasts by ascending id, and inboxes that change while a
// broadcast is on its way.
#include "agents/in_process_bus.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <utility>
#include <vector>

#include "base/virtual_executor.hpp"

namespace roboclean {
namespace {

Message to(AgentId receiver, TaskId task) {
  Message m;
  m.performative = Performative::Propose;
  m.receiver = receiver;
  m.task = task;
  return m;
}

class InProcessBusTest : public ::testing::Test {
 protected:
  // Every delivery as (receiver, task), in delivery order.
  void listen(AgentId agent) {
    bus_.subscribe(agent, [this, agent](const Message& m) { seen_.emplace_back(agent, m.task); });
  }

  VirtualExecutor ex_;
  InProcessBus bus_{ex_};
  std::vector<std::pair<AgentId, TaskId>> seen_;
};

TEST_F(InProcessBusTest, MessagesSentFromAHandlerComeAfterThoseAlreadyQueuedInSendOrder) {
  listen(2);
  // Agent 1 answers each of its first three messages with two more to agent 2.
  bus_.subscribe(1, [this](const Message& m) {
    seen_.emplace_back(1, m.task);
    if (m.task < 3) {
      bus_.send(to(2, 100 + m.task));
      bus_.send(to(2, 200 + m.task));
    }
  });
  for (TaskId t = 0; t < 3; ++t)
    bus_.send(to(1, t));
  EXPECT_TRUE(seen_.empty());  // asynchronous: nothing before the executor runs
  ex_.run_for(Duration(0));
  std::vector<std::pair<AgentId, TaskId>> expected{{1, 0},   {1, 1},   {1, 2},   {2, 100}, {2, 200},
                                                   {2, 101}, {2, 201}, {2, 102}, {2, 202}};
  EXPECT_EQ(seen_, expected);
  EXPECT_EQ(bus_.delivered(), 9U);
}

TEST_F(InProcessBusTest, ALongChainOfRepliesIsDeliveredOnceEachInOrder) {
  // Far more messages than any buffer holds at first, each sent while the previous is delivered.
  constexpr TaskId kChain = 5000;
  bus_.subscribe(1, [this](const Message& m) {
    seen_.emplace_back(1, m.task);
    if (m.task + 1 < kChain) bus_.send(to(1, m.task + 1));
  });
  bus_.send(to(1, 0));
  ex_.run_for(Duration(0));
  ASSERT_EQ(seen_.size(), size_t(kChain));
  for (TaskId t = 0; t < kChain; ++t)
    ASSERT_EQ(seen_[size_t(t)].second, t);
}

TEST_F(InProcessBusTest, ABroadcastReachesRobotAgentsByAscendingIdAndNotTheAllocator) {
  for (AgentId a : {7, kAllocatorAgent, 3, 12})
    listen(a);
  bus_.send(to(kEveryRobotAgent, 1));
  bus_.send(to(kAllocatorAgent, 2));
  ex_.run_for(Duration(0));
  std::vector<std::pair<AgentId, TaskId>> expected{{3, 1}, {7, 1}, {12, 1}, {0, 2}};
  EXPECT_EQ(seen_, expected);
}

TEST_F(InProcessBusTest, InboxesThatChangeDuringABroadcastAreServedOnceOrNotAtAll) {
  listen(1);
  listen(3);
  listen(4);
  // Agent 2 leaves agent 3 out and brings agent 9 in while the broadcast passes it.
  bus_.subscribe(2, [this](const Message& m) {
    seen_.emplace_back(2, m.task);
    bus_.unsubscribe(3);
    listen(9);
  });
  bus_.send(to(kEveryRobotAgent, 5));
  bus_.send(to(3, 6));  // agent 3 is gone by then: dropped
  ex_.run_for(Duration(0));
  std::vector<std::pair<AgentId, TaskId>> expected{{1, 5}, {2, 5}, {4, 5}, {9, 5}};
  EXPECT_EQ(seen_, expected);
}

TEST_F(InProcessBusTest, AHandlerThatThrowsLosesNothingAfterItsOwnMessage) {
  bus_.subscribe(1, [this](const Message& m) {
    seen_.emplace_back(1, m.task);
    if (m.task == 1) throw std::runtime_error("handler failed");
  });
  for (TaskId t = 0; t < 4; ++t)
    bus_.send(to(1, t));
  EXPECT_THROW(ex_.run_for(Duration(0)), std::runtime_error);  // a real executor reports it
  ex_.run_for(Duration(0));
  std::vector<std::pair<AgentId, TaskId>> expected{{1, 0}, {1, 1}, {1, 2}, {1, 3}};
  EXPECT_EQ(seen_, expected);
}

TEST_F(InProcessBusTest, AHandlerThatRunsTheExecutorDoesNotDisturbThePassUnderWay) {
  bus_.subscribe(1, [this](const Message& m) {
    seen_.emplace_back(1, m.task);
    if (m.task == 0) {
      bus_.send(to(1, 10));
      ex_.run_for(Duration(0));  // runs the drain the send posted, inside this one
    }
  });
  for (TaskId t = 0; t < 3; ++t)
    bus_.send(to(1, t));
  ex_.run_for(Duration(0));
  std::vector<std::pair<AgentId, TaskId>> expected{{1, 0}, {1, 1}, {1, 2}, {1, 10}};
  EXPECT_EQ(seen_, expected);
}

}  // namespace
}  // namespace roboclean
