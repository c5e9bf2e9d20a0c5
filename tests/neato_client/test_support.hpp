// Shared helpers of the Neato client tests: a scripted transport, a thread-safe executor
// pumped by the test thread, a deterministic environment and a log capture.
#pragma once

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "base/executor.hpp"
#include "neato_client/http_transport.hpp"
#include "neato_client/retry.hpp"
#include "tests/support/eventually.hpp"

namespace roboclean::neato::testing {

// A handler's failure whose message holds this marker never left the machine (connect failed).
inline constexpr std::string_view kNotSent = "[not sent]";

// Answers every request with a handler; keeps what was asked.
class FakeTransport final : public HttpTransport {
 public:
  using Handler = std::function<Result<HttpResponse>(const HttpRequest&)>;
  explicit FakeTransport(Handler handler = {}) : handler_(std::move(handler)) {}
  void set_handler(Handler h) {
    std::lock_guard g(mutex_);
    handler_ = std::move(h);
  }
  Result<HttpResponse> perform(const HttpRequest& request) override {
    Handler h;
    {
      std::lock_guard g(mutex_);
      requests_.push_back(request);
      h = handler_;
    }
    return h(request);
  }
  Exchange exchange(const HttpRequest& request) override {
    auto r = perform(request);
    const bool sent = r || r.error().message.find(kNotSent) == std::string::npos;
    return {std::move(r), sent};
  }
  std::vector<HttpRequest> requests() const {
    std::lock_guard g(mutex_);
    return requests_;
  }
  size_t count(std::string_view url_part) const {
    std::lock_guard g(mutex_);
    size_t n = 0;
    for (const auto& r : requests_)
      n += r.url.find(url_part) != std::string::npos;
    return n;
  }

 private:
  mutable std::mutex mutex_;
  Handler handler_;
  std::vector<HttpRequest> requests_;
};

inline HttpResponse json_response(int status, const nlohmann::json& body) {
  return HttpResponse{status, {{"content-type", "application/json"}}, body.dump()};
}

inline std::string header_of(const HttpRequest& r, std::string_view name) {
  for (const auto& [k, v] : r.headers)
    if (k == name) return v;
  return {};
}

// A fixed wall clock that tests move, sleeps that only record, a counter for "random".
struct FakeEnv {
  std::mutex mutex;
  TimePoint now =
      TimePoint{std::chrono::sys_days{std::chrono::year{2026} / 4 / 8} + std::chrono::hours{12}};
  std::vector<Duration> sleeps;
  uint64_t next_random = 12345;

  Environment env() {
    return Environment{[this] {
                         std::lock_guard g(mutex);
                         return now;
                       },
                       [this] {
                         std::lock_guard g(mutex);
                         return SteadyTime{now.time_since_epoch()};
                       },
                       [this](Duration d) {
                         std::lock_guard g(mutex);
                         sleeps.push_back(d);
                         now += d;
                       },
                       [this] {
                         std::lock_guard g(mutex);
                         return next_random++;
                       }};
  }
};

// Posted callbacks wait until the test thread pumps them: completions then run on that thread.
class PumpExecutor final : public Executor {
 public:
  TimePoint now() const override { return TimePoint{}; }
  SteadyTime steady_now() const override { return SteadyTime{}; }
  TimerId schedule_after(Duration, Callback fn) override {
    post(std::move(fn));
    return 0;
  }
  TimerId schedule_at(TimePoint, Callback fn) override {
    post(std::move(fn));
    return 0;
  }
  void cancel(TimerId) override {}
  void post(Callback fn) override {
    {
      std::lock_guard g(mutex_);
      queue_.push_back(std::move(fn));
    }
    cv_.notify_all();
  }
  // Runs callbacks until @p done() holds; false after scaled(@p timeout).
  bool pump_until(const std::function<bool()>& done,
                  std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    const auto deadline = std::chrono::steady_clock::now() + roboclean::testing::scaled(timeout);
    while (!done()) {
      std::unique_lock lock(mutex_);
      if (!cv_.wait_until(lock, deadline, [this] { return !queue_.empty(); })) return false;
      auto fn = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      fn();
    }
    return true;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Callback> queue_;
};

// Sends spdlog's default logger into a string for the lifetime of the object.
class LogCapture {
 public:
  LogCapture() : previous_(spdlog::default_logger()) {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out_);
    auto logger = std::make_shared<spdlog::logger>("capture", sink);
    logger->set_level(spdlog::level::trace);
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  std::string text() {
    spdlog::default_logger()->flush();
    return out_.str();
  }

 private:
  std::ostringstream out_;
  std::shared_ptr<spdlog::logger> previous_;
};

}  // namespace roboclean::neato::testing
