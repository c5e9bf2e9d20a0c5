#include "daemon/api/event_hub.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace roboclean::api {

std::optional<std::string> EventHub::Subscription::next(Duration timeout) {
  std::unique_lock lock(mutex_);
  ready_.wait_for(lock, timeout, [&] { return closed_ || !queue_.empty(); });
  if (queue_.empty()) return std::nullopt;
  std::string e = std::move(queue_.front());
  queue_.pop_front();
  return e;
}

bool EventHub::Subscription::closed() const {
  std::lock_guard lock(mutex_);
  return closed_;
}

std::shared_ptr<EventHub::Subscription> EventHub::subscribe() {
  auto s = std::make_shared<Subscription>();
  std::lock_guard lock(mutex_);
  s->closed_ = closed_;
  subs_.push_back(s);
  return s;
}

std::shared_ptr<EventHub::Subscription> EventHub::try_subscribe(size_t max_subscribers) {
  auto s = std::make_shared<Subscription>();
  std::lock_guard lock(mutex_);
  if (subs_.size() >= max_subscribers) return nullptr;
  s->closed_ = closed_;
  subs_.push_back(s);
  return s;
}

void EventHub::unsubscribe(const std::shared_ptr<Subscription>& s) {
  std::lock_guard lock(mutex_);
  std::erase(subs_, s);
}

void EventHub::publish(std::string_view kind, std::string_view data) {
  {
    std::lock_guard lock(mutex_);
    std::string text = fmt::format("id: {}\nevent: {}\ndata: {}\n\n", next_id_++, kind, data);
    for (auto& s : subs_) {
      std::lock_guard sl(s->mutex_);
      if (s->queue_.size() >= kQueueLimit) s->queue_.pop_front();
      s->queue_.push_back(text);
      s->ready_.notify_one();
    }
  }
  if (listener_) listener_(kind, data);
}

void EventHub::close() {
  std::lock_guard lock(mutex_);
  closed_ = true;
  for (auto& s : subs_) {
    std::lock_guard sl(s->mutex_);
    s->closed_ = true;
    s->ready_.notify_all();
  }
}

size_t EventHub::subscribers() const {
  std::lock_guard lock(mutex_);
  return subs_.size();
}

}  // namespace roboclean::api
