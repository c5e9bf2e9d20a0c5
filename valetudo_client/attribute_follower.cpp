#include "valetudo_client/attribute_follower.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <exception>
#include <nlohmann/json.hpp>

#include "base/caught.hpp"

namespace roboclean::valetudo {

AttributeFollower::AttributeFollower(std::string name, EventSource& source,
                                     EventSource::Request request, Pushed pushed,
                                     Duration first_backoff, Duration max_backoff)
    : name_(std::move(name)),
      source_(source),
      request_(std::move(request)),
      pushed_(std::move(pushed)),
      first_backoff_(first_backoff),
      max_backoff_(max_backoff),
      thread_([this] { run(); }) {}

AttributeFollower::~AttributeFollower() {
  stop();
}

void AttributeFollower::stop() {
  {
    std::lock_guard g(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

FollowerCounts AttributeFollower::counts() const {
  std::lock_guard g(mutex_);
  return counts_;
}

bool AttributeFollower::wait(Duration d) {
  std::unique_lock g(mutex_);
  return !wake_.wait_for(g, d, [this] { return stopping_; });
}

void AttributeFollower::run() {
  Duration backoff = first_backoff_;
  std::string last_failure;
  const auto keep_going = [this] {
    std::lock_guard g(mutex_);
    return !stopping_;
  };
  while (keep_going()) {
    uint64_t events_before = 0;
    {
      std::lock_guard g(mutex_);
      ++counts_.connects;
      events_before = counts_.events;
    }
    Result<void> ended = [&]() -> Result<void> {
      try {  // exception barrier: a stream never takes the daemon down
        return source_.follow(
            request_, [this](const SseEvent& e) { on_event(e); }, keep_going);
      } catch (const std::exception& e) {
        count_caught("valetudo");
        return fail(Errc::Protocol, std::string("internal error: ") + e.what());
      }
    }();
    if (!keep_going()) break;
    if (counts().events > events_before) {
      backoff = first_backoff_;  // it worked for a while: a fresh start
      if (!last_failure.empty()) spdlog::info("valetudo: {}: state stream open again", name_);
      last_failure.clear();
    }
    const std::string why = ended ? std::string("it ended") : ended.error().message;
    // Said once per cause: a robot that is switched off would otherwise fill the log.
    if (why != last_failure)
      spdlog::warn("valetudo: {}: state stream lost ({}); polling until it is back", name_, why);
    last_failure = why;
    if (!wait(backoff)) break;
    backoff = std::min(backoff * 2, max_backoff_);
  }
}

// Called from inside libcurl: nothing may be thrown through it.
void AttributeFollower::on_event(const SseEvent& e) noexcept {
  if (e.type != "StateAttributesUpdated") return;
  try {
    take(e);
  } catch (const std::exception& ex) {
    spdlog::error("valetudo: {}: state event failed: {}", name_, ex.what());
    count_caught("valetudo");
  } catch (...) {
    spdlog::error("valetudo: {}: state event failed", name_);
    count_caught("valetudo");
  }
}

Result<Attributes> parse_attribute_event(std::string_view data, std::string_view robot) {
  auto event = nlohmann::json::parse(data, nullptr, false);
  if (event.is_discarded())
    return fail(Errc::Protocol, std::string(robot) + ": state event is not JSON");
  return parse_attributes(event, robot);
}

void AttributeFollower::take(const SseEvent& e) {
  auto attributes = parse_attribute_event(e.data, name_);
  if (!attributes) {
    {
      std::lock_guard g(mutex_);
      ++counts_.bad_events;
    }
    if (!std::exchange(said_bad_event_, true))
      spdlog::warn("valetudo: {}: state event not understood (later ones not logged): {}", name_,
                   attributes.error().message);
    return;
  }
  {
    std::lock_guard g(mutex_);
    ++counts_.events;
  }
  pushed_(*attributes);
}

}  // namespace roboclean::valetudo
