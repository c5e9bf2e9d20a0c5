// Agent messages (FIPA contract net, docs/architecture.md) and the port they travel over.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "agents/task.hpp"
#include "base/time.hpp"

namespace roboclean {

using AgentId = int32_t;  // robot agents use their robot's id
inline constexpr AgentId kAllocatorAgent = 0;
inline constexpr AgentId kEveryRobotAgent = -1;  // a call for proposals goes to all of them

enum class Performative : uint8_t {
  Cfp,             // manager -> every robot agent: bid for `task`
  Propose,         // bidder -> manager: `value` is the bid
  Refuse,          // bidder -> manager: cannot take the task (the paper's infinity)
  AcceptProposal,  // manager -> winner
  RejectProposal,  // manager -> every robot agent; all bidders but the winner (in `value`) lost
  InformDone,      // contractor -> manager: the task is done
  Failure,         // contractor -> manager: the task could not be done; re-advertise it
  RobotOnline,     // robot agent -> allocator
  RobotOffline,    // robot agent -> allocator, after its tasks were handed back
  // Recontracting by exchange: may `task` and one of `candidates`, held by two robots, swap?
  CfpExchange,      // manager -> every robot agent
  ProposeExchange,  // bidder -> manager: `exchange`, one price pair per candidate
};

// A robot's prices for one exchange candidate: its plan as it is and with the swap made, each
// priced the way it bids (nullopt: the swap is not one it is part of, or it refuses it).
struct ExchangePrice {
  std::optional<double> now;
  std::optional<double> swapped;
};

struct Message {
  Performative performative = Performative::Cfp;
  AgentId sender = 0;
  AgentId receiver = 0;
  uint64_t conversation = 0;  // the auction
  TaskId task = 0;
  double value = 0.0;
  TimePoint reply_by{};
  std::string reason;
  int32_t priority = 0;            // a call for proposals: the task's (urgent work may preempt)
  std::vector<TaskId> candidates;  // CfpExchange: the tasks `task` may swap with
  std::vector<ExchangePrice> exchange;  // ProposeExchange: parallel to the call's candidates
};

const char* to_string(Performative p);

/// Delivers messages between agents. Delivery is asynchronous and in send order.
class Bus {
 public:
  using Handler = std::function<void(const Message&)>;
  virtual ~Bus() = default;

  /// Registers the agent's inbox; robot agents (id > 0) also receive kEveryRobotAgent messages.
  virtual void subscribe(AgentId agent, Handler handler) = 0;
  virtual void unsubscribe(AgentId agent) = 0;
  virtual void send(Message message) = 0;
};

}  // namespace roboclean
