#include "neato_client/retry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <random>
#include <thread>

#include "base/text.hpp"
#include "neato_client/signing.hpp"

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

std::optional<Duration> parse_retry_after(std::string_view value, TimePoint now, Duration max) {
  value = trim_blanks(value);
  if (value.empty()) return std::nullopt;
  max = std::max(max, Duration{0});
  if (std::all_of(value.begin(), value.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    uint64_t secs = 0;
    auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), secs);
    // Too many digits for 64 bits is still a number of seconds: far beyond any clamp.
    if (ec == std::errc::result_out_of_range) return max;
    if (ec != std::errc{} || p != value.data() + value.size()) return std::nullopt;
    const uint64_t max_secs = uint64_t(max.count() / 1000);
    if (secs >= max_secs) return max;
    return Duration{int64_t(secs) * 1000};
  }
  TimePoint at;
  if (!parse_http_date(value, at)) return std::nullopt;
  // Both points lie within years 0..9999 in milliseconds: the difference fits easily.
  if (at <= now) return Duration{0};
  return std::min(Duration{at - now}, max);
}

std::optional<SteadyTime> HoldOff::until(const std::string& channel) const {
  std::lock_guard g(mutex_);
  auto it = until_.find(channel);
  if (it == until_.end()) return std::nullopt;
  return it->second;
}

void HoldOff::hold(const std::string& channel, SteadyTime until) {
  std::lock_guard g(mutex_);
  auto [it, fresh] = until_.try_emplace(channel, until);
  if (!fresh) it->second = std::max(it->second, until);
}

namespace {

bool worth_retrying(const Exchange& e, Idempotency idempotency) {
  if (idempotency == Idempotency::Idempotent) return is_transient(e.result);
  // A command that may have reached the robot is never sent twice; 429 means "not run".
  if (!e.result) return !e.sent;
  return e.result->status == 429;
}

}  // namespace

Exchange exchange_with_retry(HttpTransport& transport, const std::function<HttpRequest()>& build,
                             const RetryLimits& limits, Environment& env, RetryContext context) {
  const int32_t attempts = std::max<int32_t>(limits.max_attempts, 1);
  for (int32_t attempt = 0;; ++attempt) {
    HttpRequest request = build();
    if (context.hold_off != nullptr) {
      if (auto until = context.hold_off->until(request.channel)) {
        const SteadyTime now = env.steady_now();
        if (*until > now) {
          const auto wait = std::chrono::duration_cast<std::chrono::seconds>(*until - now);
          return {fail(Errc::Transport,
                       fmt::format("the cloud asked for a pause (Retry-After): {} s left, not sent",
                                   wait.count() + 1)),
                  false};
        }
      }
    }
    Exchange e = transport.exchange(request);
    if (!worth_retrying(e, context.idempotency)) return e;
    std::optional<Duration> after;
    if (e.result && (e.result->status == 429 || e.result->status == 503))
      after = parse_retry_after(e.result->header("retry-after"), env.now(), limits.max_retry_after);
    if (after && *after > limits.max_backoff) {
      // Too long to wait on a worker thread: remember it and let the caller come back.
      if (context.hold_off != nullptr)
        context.hold_off->hold(request.channel, env.steady_now() + *after);
      return e;
    }
    if (attempt + 1 >= attempts) {
      if (after && context.hold_off != nullptr)
        context.hold_off->hold(request.channel, env.steady_now() + *after);
      return e;
    }
    Duration delay = backoff_delay(limits, attempt, env.random());
    if (after) delay = std::max(delay, *after);
    env.sleep(delay);
  }
}

Result<HttpResponse> perform_with_retry(HttpTransport& transport,
                                        const std::function<HttpRequest()>& build,
                                        const RetryLimits& limits, Environment& env,
                                        HoldOff* hold_off) {
  return exchange_with_retry(transport, build, limits, env, {hold_off, Idempotency::Idempotent})
      .result;
}

}  // namespace roboclean::neato
