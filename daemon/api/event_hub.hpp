// Fan-out of live events to server-sent-event clients. publish() never blocks on a client: each
// subscription has a bounded queue, and a client that falls behind loses its oldest events.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/time.hpp"

namespace roboclean::api {

class EventHub {
 public:
  class Subscription {
   public:
    // The next event as SSE text, or nullopt after `timeout` (send a keep-alive) or on close.
    std::optional<std::string> next(Duration timeout);
    bool closed() const;

   private:
    friend class EventHub;
    mutable std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<std::string> queue_;
    bool closed_ = false;
  };

  std::shared_ptr<Subscription> subscribe();
  // A subscription unless @p max_subscribers are subscribed already (then null).
  std::shared_ptr<Subscription> try_subscribe(size_t max_subscribers);
  void unsubscribe(const std::shared_ptr<Subscription>& s);
  // `data` is one line of JSON. Called on the executor.
  void publish(std::string_view kind, std::string_view data);
  // Also hears every event, on the executor as publish() is called (the MQTT bridge).
  using Listener = std::function<void(std::string_view kind, std::string_view data)>;
  void set_listener(Listener listener) { listener_ = std::move(listener); }
  // Ends every stream (at shutdown).
  void close();
  size_t subscribers() const;

 private:
  static constexpr size_t kQueueLimit = 1000;
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<Subscription>> subs_;
  uint64_t next_id_ = 1;
  bool closed_ = false;
  Listener listener_;
};

}  // namespace roboclean::api
