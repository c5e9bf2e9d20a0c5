// spdlog loggers per component: to the journal when systemd gave us a journal stream
// ($JOURNAL_STREAM), to stderr otherwise. Allergen alerts also go to a JSON-lines file.
#pragma once

#include <spdlog/logger.h>

#include <cstdio>
#include <memory>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "agents/result.hpp"
#include "daemon/config/config.hpp"

namespace roboclean::service {

// Creates the loggers (daemon, api, store, fleet, agents, backend, sensors) once.
void init_logging();
// Applies the levels of `settings` (again on every reload).
void apply_log_levels(const config::LogSettings& settings);
// The logger of a component; unknown names get the "daemon" logger.
std::shared_ptr<spdlog::logger> logger(const std::string& component);
bool logging_to_journal();

// Appends one JSON object per line to <logs_dir>/allergens.jsonl, flushed at once.
class JsonLinesLog {
 public:
  JsonLinesLog() = default;
  ~JsonLinesLog();
  JsonLinesLog(const JsonLinesLog&) = delete;
  JsonLinesLog& operator=(const JsonLinesLog&) = delete;

  Result<void> open(const std::string& path);
  Result<void> write(const nlohmann::json& record);
  const std::string& path() const { return path_; }

 private:
  std::mutex mutex_;
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace roboclean::service
