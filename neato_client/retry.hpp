// Retries with capped, fully jittered exponential backoff (daemon-conventions.md §3.5).
#pragma once

#include <cstdint>
#include <functional>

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

// Performs the request built by @p build (rebuilt per attempt, e.g. for a fresh Date) up to
// limits.max_attempts times while the outcome is transient. Honours Retry-After (clamped).
Result<HttpResponse> perform_with_retry(HttpTransport& transport,
                                        const std::function<HttpRequest()>& build,
                                        const RetryLimits& limits, Environment& env);

}  // namespace roboclean::neato
