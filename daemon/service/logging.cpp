#include "daemon/service/logging.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>

namespace roboclean::service {
namespace {

constexpr const char* kComponents[] = {"daemon", "api",     "store",  "fleet",
                                       "agents", "backend", "sensors"};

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

void apply_log_levels(const config::LogSettings& settings) {
  init_logging();
  auto base = spdlog::level::from_str(settings.level);
  for (const char* name : kComponents) {
    auto it = settings.components.find(name);
    spdlog::get(name)->set_level(
        it != settings.components.end() ? spdlog::level::from_str(it->second) : base);
  }
}

std::shared_ptr<spdlog::logger> logger(const std::string& component) {
  init_logging();
  auto l = spdlog::get(component);
  return l != nullptr ? l : spdlog::get("daemon");
}

JsonLinesLog::~JsonLinesLog() {
  if (file_ != nullptr) std::fclose(file_);
}

Result<void> JsonLinesLog::open(const std::string& path) {
  std::lock_guard lock(mutex_);
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (f == nullptr) return fail(Errc::Io, fmt::format("{}: {}", path, std::strerror(errno)));
  if (file_ != nullptr) std::fclose(file_);
  file_ = f;
  path_ = path;
  return {};
}

Result<void> JsonLinesLog::write(const nlohmann::json& record) {
  std::lock_guard lock(mutex_);
  if (file_ == nullptr) return fail(Errc::Io, "allergen log is not open");
  std::string line = record.dump() + "\n";
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0) {
    return fail(Errc::Io, fmt::format("{}: {}", path_, std::strerror(errno)));
  }
  return {};
}

}  // namespace roboclean::service
