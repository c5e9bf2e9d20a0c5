#include "mqtt_client/outbox.hpp"

#include <algorithm>

namespace roboclean::mqtt {

void Outbox::erase(List::iterator it) {
  if (it->kind == Delivery::State) state_by_topic_.erase(it->topic);
  pending_.erase(it);
}

bool Outbox::make_room(std::optional<OutMessage>& dropped) {
  if (size() < capacity_) return true;
  auto state = std::find_if(pending_.begin(), pending_.end(),
                            [](const OutMessage& m) { return m.kind == Delivery::State; });
  if (state != pending_.end()) {
    erase(state);
    ++dropped_state_;
    return true;
  }
  if (pending_.empty()) return false;  // all in flight: the new one waits its turn
  dropped = std::move(pending_.front());
  pending_.pop_front();
  ++dropped_events_;
  return true;
}

std::optional<OutMessage> Outbox::push(OutMessage m) {
  std::optional<OutMessage> dropped;
  if (m.kind == Delivery::State) {
    if (auto it = state_by_topic_.find(m.topic); it != state_by_topic_.end()) {
      *it->second = std::move(m);  // the newer value takes the older one's place in the line
      return dropped;
    }
  }
  if (!make_room(dropped)) {
    // Everything is in flight (a capacity below the in-flight window): count the new one.
    if (m.kind == Delivery::State) {
      ++dropped_state_;
      return dropped;
    }
    ++dropped_events_;
    return m;
  }
  pending_.push_back(std::move(m));
  if (pending_.back().kind == Delivery::State) {
    state_by_topic_[pending_.back().topic] = std::prev(pending_.end());
  }
  return dropped;
}

std::optional<OutMessage> Outbox::take() {
  if (pending_.empty()) return std::nullopt;
  if (pending_.front().kind == Delivery::State) state_by_topic_.erase(pending_.front().topic);
  OutMessage m = std::move(pending_.front());
  pending_.pop_front();
  return m;
}

void Outbox::sent(int id, OutMessage m) {
  in_flight_[id] = std::move(m);
}

void Outbox::put_back(OutMessage m) {
  if (m.kind == Delivery::State && state_by_topic_.contains(m.topic)) return;  // a newer waits
  pending_.push_front(std::move(m));
  if (pending_.front().kind == Delivery::State) {
    state_by_topic_[pending_.front().topic] = pending_.begin();
  }
}

std::optional<OutMessage> Outbox::acknowledged(int id) {
  auto it = in_flight_.find(id);
  if (it == in_flight_.end()) return std::nullopt;
  OutMessage m = std::move(it->second);
  in_flight_.erase(it);
  return m;
}

void Outbox::connection_lost() {
  for (auto it = in_flight_.rbegin(); it != in_flight_.rend(); ++it)
    put_back(std::move(it->second));
  in_flight_.clear();
}

}  // namespace roboclean::mqtt
