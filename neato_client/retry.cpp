#include "neato_client/retry.hpp"

#include <algorithm>
#include <charconv>
#include <mutex>
#include <random>
#include <thread>

namespace roboclean::neato {

Environment Environment::system() {
  auto rng = std::make_shared<std::mt19937_64>(std::random_device{}());
  auto lock = std::make_shared<std::mutex>();
  return Environment{
      [] { return std::chrono::time_point_cast<Duration>(std::chrono::system_clock::now()); },
      [] { return std::chrono::time_point_cast<Duration>(std::chrono::steady_clock::now()); },
      [](Duration d) { std::this_thread::sleep_for(d); },
      [rng, lock] {
        std::lock_guard g(*lock);
        return (*rng)();
      }};
}

Duration backoff_delay(const RetryLimits& limits, int32_t retry, uint64_t random) {
  int64_t cap = std::max<int64_t>(limits.initial_backoff.count(), 1);
  for (int32_t i = 0; i < retry && cap < limits.max_backoff.count(); ++i)
    cap *= 2;
  cap = std::min<int64_t>(cap, std::max<int64_t>(limits.max_backoff.count(), 1));
  return Duration{int64_t(random % uint64_t(cap + 1))};
}

bool is_transient(const Result<HttpResponse>& r) {
  if (!r) return r.error().code == Errc::Transport || r.error().code == Errc::Timeout;
  return r->status >= 500 || r->status == 429;
}

Result<HttpResponse> perform_with_retry(HttpTransport& transport,
                                        const std::function<HttpRequest()>& build,
                                        const RetryLimits& limits, Environment& env) {
  const int32_t attempts = std::max<int32_t>(limits.max_attempts, 1);
  for (int32_t attempt = 0;; ++attempt) {
    Result<HttpResponse> r = transport.perform(build());
    if (!is_transient(r) || attempt + 1 >= attempts) return r;
    Duration delay = backoff_delay(limits, attempt, env.random());
    if (r) {
      const std::string after = r->header("retry-after");
      int64_t secs = 0;
      auto [p, ec] = std::from_chars(after.data(), after.data() + after.size(), secs);
      // Clamped before the conversion to ms, which overflows for huge values.
      if (ec == std::errc{} && p == after.data() + after.size() && secs >= 0) {
        secs = std::min<int64_t>(secs, limits.max_backoff.count() / 1000 + 1);
        delay = std::max(delay, std::min(Duration{secs * 1000}, limits.max_backoff));
      }
    }
    env.sleep(delay);
  }
}

}  // namespace roboclean::neato
