// Server-sent events (text/event-stream), as Valetudo's /sse routes send them: a parser that
// takes the bytes in any chunks, and a port for the long-lived GET that carries them.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "base/result.hpp"
#include "base/time.hpp"

namespace roboclean::valetudo {

struct SseEvent {
  std::string type = "message";  // the `event:` field
  std::string data;              // the `data:` lines, joined by '\n'
};

// The WHATWG event-stream rules: lines end in CRLF, LF or CR; a blank line dispatches; `:`
// starts a comment (Valetudo's keep-alive); unknown fields are ignored.
class SseParser {
 public:
  explicit SseParser(size_t max_event_bytes) : max_event_bytes_(max_event_bytes) {}
  // Every event the bytes complete goes to @p on_event. An event or line longer than the cap
  // is an error (Errc::Protocol); the stream must then be dropped.
  Result<void> feed(std::string_view bytes, const std::function<void(const SseEvent&)>& on_event);

 private:
  Result<void> line(std::string_view text, const std::function<void(const SseEvent&)>& on_event);

  size_t max_event_bytes_;
  std::string line_;
  bool after_cr_ = false;  // a CR ended the last line: an LF right after it is part of it
  SseEvent event_;
  bool has_data_ = false;
};

/// A long-lived GET whose reply is an event stream.
class EventSource {
 public:
  struct Request {
    std::string url;
    std::vector<std::pair<std::string, std::string>> headers;  // secrets allowed: never logged
  };
  using OnEvent = std::function<void(const SseEvent&)>;
  using KeepGoing = std::function<bool()>;

  virtual ~EventSource() = default;
  /// Blocks until the stream ends or fails (an error naming the path), or until @p keep_going
  /// returns false (asked at least once a second; then it returns success). Events reach
  /// @p on_event on the calling thread, in order.
  virtual Result<void> follow(const Request& request, const OnEvent& on_event,
                              const KeepGoing& keep_going) = 0;
};

struct CurlEventSourceOptions {
  Duration connect{3'000};
  // Nothing at all (not even a keep-alive comment, which Valetudo sends every 5 s) for this
  // long: the robot or the network is gone, and the stream is given up.
  Duration idle{15'000};
  size_t max_event_bytes = size_t{4} << 20;  // the whole-map stream sends a few MiB
};

// On libcurl, plain HTTP allowed (Valetudo has no HTTPS). curl_global_init must have been
// called. Thread-safe: each follow() has a handle of its own.
class CurlEventSource final : public EventSource {
 public:
  explicit CurlEventSource(CurlEventSourceOptions options = {}) : options_(options) {}
  Result<void> follow(const Request& request, const OnEvent& on_event,
                      const KeepGoing& keep_going) override;

 private:
  CurlEventSourceOptions options_;
};

}  // namespace roboclean::valetudo
