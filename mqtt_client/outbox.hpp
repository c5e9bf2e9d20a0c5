// The link's bounded outbox: what waits for the broker and what it has not acknowledged yet.
// libmosquitto would queue without limit while the broker is away; this does not. A state value
// replaces the older one of its topic still waiting, a full outbox drops the oldest state value
// first, and an event only when nothing else is left (counted; the link logs each one).
#pragma once

#include <cstddef>
#include <list>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>

#include "mqtt_client/mqtt_link.hpp"

namespace roboclean::mqtt {

class Outbox {
 public:
  explicit Outbox(size_t capacity) : capacity_(capacity) {}

  /// Queues @p m; returns the event dropped to make room, if one had to be.
  std::optional<OutMessage> push(OutMessage m);
  /// The next message to send, moved to the in-flight list under @p id once sent().
  std::optional<OutMessage> take();
  void sent(int id, OutMessage m);
  /// A message take() gave that could not be sent now: it goes back to the front.
  void put_back(OutMessage m);
  /// The broker acknowledged @p id: it leaves the outbox (returned; nullopt for an unknown id).
  std::optional<OutMessage> acknowledged(int id);
  /// The connection ended: unacknowledged messages go to the front, in their order, to be
  /// sent again on the next connection (a duplicate is harmless: every payload is idempotent).
  void connection_lost();

  size_t size() const { return pending_.size() + in_flight_.size(); }
  size_t in_flight() const { return in_flight_.size(); }
  uint64_t dropped_state() const { return dropped_state_; }
  uint64_t dropped_events() const { return dropped_events_; }

 private:
  using List = std::list<OutMessage>;
  void erase(List::iterator it);
  bool make_room(std::optional<OutMessage>& dropped);

  size_t capacity_;
  List pending_;
  std::unordered_map<std::string, List::iterator> state_by_topic_;  // pending state values
  std::map<int, OutMessage> in_flight_;  // by message id; ids grow, so in send order
  uint64_t dropped_state_ = 0;
  uint64_t dropped_events_ = 0;
};

}  // namespace roboclean::mqtt
