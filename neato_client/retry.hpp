// Retries with capped, fully jittered exponential backoff (daemon-conventions.md §3.5), and the
// cloud's own pauses (429/503 with Retry-After), kept per channel (one robot, or Beehive).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "base/result.hpp"
#include "base/time.hpp"
#include "neato_client/http_transport.hpp"
#include "neato_client/neato_config.hpp"

namespace roboclean::neato {

// The client's view of time and chance, injected so that tests run without sleeping.
struct Environment {
  std::function<TimePoint()> now;          // wall clock (Date headers)
  std::function<SteadyTime()> steady_now;  // monotonic clock (login cooldown)
  std::function<void(Duration)> sleep;     // blocks the calling worker thread
  std::function<uint64_t()> random;        // uniform 64-bit values
  static Environment system();             // the real clock, real sleep, a seeded mt19937_64
};

// The delay before retry number @p retry (0-based): uniform in [0, min(max, initial * 2^retry)].
Duration backoff_delay(const RetryLimits& limits, int32_t retry, uint64_t random);

// True for faults worth retrying: no response at all, 5xx, 429.
bool is_transient(const Result<HttpResponse>& r);

// A Retry-After value (delta-seconds or an HTTP-date, RFC 9110 §10.2.3) as a delay from @p now,
// clamped to [0, @p max]; nullopt when it is neither form. Never overflows.
std::optional<Duration> parse_retry_after(std::string_view value, TimePoint now, Duration max);

/// Until when the cloud asked to leave each channel alone. Thread-safe.
class HoldOff {
 public:
  std::optional<SteadyTime> until(const std::string& channel) const;
  // Keeps the later of the present hold and @p until.
  void hold(const std::string& channel, SteadyTime until);

 private:
  mutable std::mutex mutex_;
  std::map<std::string, SteadyTime> until_;
};

enum class Idempotency : uint8_t {
  Idempotent,  // reads: retried after any transient fault
  Command,     // changes the robot: retried only when it provably did not arrive or was not run
};

struct RetryContext {
  HoldOff* hold_off = nullptr;  // null: Retry-After only delays the retries of this call
  Idempotency idempotency = Idempotency::Idempotent;
};

// Performs the request built by @p build (rebuilt per attempt, e.g. for a fresh Date) up to
// limits.max_attempts times while the outcome is transient (for commands: not sent, or 429).
// A Retry-After up to limits.max_backoff is slept; a longer one (clamped to
// limits.max_retry_after) ends the call and, with a HoldOff, fails later calls on that channel
// without sending anything until it has passed.
Exchange exchange_with_retry(HttpTransport& transport, const std::function<HttpRequest()>& build,
                             const RetryLimits& limits, Environment& env, RetryContext context);

// exchange_with_retry() for idempotent requests, without the delivery flag.
Result<HttpResponse> perform_with_retry(HttpTransport& transport,
                                        const std::function<HttpRequest()>& build,
                                        const RetryLimits& limits, Environment& env,
                                        HoldOff* hold_off = nullptr);

}  // namespace roboclean::neato
