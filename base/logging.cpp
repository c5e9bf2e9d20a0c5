#include "base/logging.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <mutex>

namespace roboclean {
namespace {

constexpr const char* kComponents[] = {"daemon", "api",     "store",   "fleet",
                                       "agents", "backend", "sensors", "mqtt"};

bool journal_requested() {
  return std::getenv("JOURNAL_STREAM") != nullptr;
}

}  // namespace

bool logging_to_journal() {
  return journal_requested();
}

void init_logging() {
  static std::once_flag once;
  std::call_once(once, [] {
    spdlog::sink_ptr sink;
    if (journal_requested()) {
      // The journal stamps time and priority itself; the sink maps levels to syslog priorities.
      sink = std::make_shared<spdlog::sinks::systemd_sink_mt>("robocleand");
    } else {
      sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
      sink->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ [%n] %v");
    }
    for (const char* name : kComponents) {
      auto l = std::make_shared<spdlog::logger>(name, sink);
      l->set_level(spdlog::level::info);
      l->flush_on(spdlog::level::warn);
      spdlog::register_logger(l);
    }
  });
}

void apply_log_levels(const std::string& level,
                      const std::map<std::string, std::string>& components) {
  init_logging();
  auto base = spdlog::level::from_str(level);
  for (const char* name : kComponents) {
    auto it = components.find(name);
    spdlog::get(name)->set_level(it != components.end() ? spdlog::level::from_str(it->second)
                                                        : base);
  }
}

std::shared_ptr<spdlog::logger> logger(const std::string& component) {
  init_logging();
  auto l = spdlog::get(component);
  return l != nullptr ? l : spdlog::get("daemon");
}

}  // namespace roboclean
