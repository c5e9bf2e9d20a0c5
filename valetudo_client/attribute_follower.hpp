// Follows one robot's state-attribute stream (/api/v2/robot/state/attributes/sse) on a thread
// of its own. Real robots push after every status read; each pushed set of attributes goes to
// the callback. A dropped stream is opened again with backoff. A robot that never pushes (the
// real mock robot) costs one idle connection, and its agent polls as always.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "valetudo_client/event_stream.hpp"
#include "valetudo_client/valetudo_state.hpp"

namespace roboclean::valetudo {

struct FollowerCounts {
  uint64_t connects = 0;  // streams opened (attempts)
  uint64_t events = 0;    // attribute events read well
  uint64_t bad_events = 0;
};

// The data of a StateAttributesUpdated event: the same attribute array as the REST route's.
Result<Attributes> parse_attribute_event(std::string_view data, std::string_view robot);

class AttributeFollower {
 public:
  using Pushed = std::function<void(const Attributes&)>;
  // @p name names the robot in logs; @p pushed runs on the follower's thread.
  AttributeFollower(std::string name, EventSource& source, EventSource::Request request,
                    Pushed pushed, Duration first_backoff = Duration{1'000},
                    Duration max_backoff = Duration{30'000});
  ~AttributeFollower();  // stop()
  AttributeFollower(const AttributeFollower&) = delete;
  AttributeFollower& operator=(const AttributeFollower&) = delete;

  // Ends the stream (within a second) and joins the thread.
  void stop();
  FollowerCounts counts() const;

 private:
  void run();
  void on_event(const SseEvent& e) noexcept;
  void take(const SseEvent& e);
  bool wait(Duration d);  // false once stopping

  std::string name_;
  EventSource& source_;
  EventSource::Request request_;
  Pushed pushed_;
  Duration first_backoff_, max_backoff_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  FollowerCounts counts_;
  bool said_bad_event_ = false;  // follower thread only
  std::thread thread_;           // last: it starts once the rest is ready
};

}  // namespace roboclean::valetudo
