// spdlog loggers per component: to the journal when systemd gave us a journal stream
// ($JOURNAL_STREAM), to stderr otherwise. (Allergen hits also go to <logs_dir>/allergens.jsonl,
// written by the allergen pipeline.)
#pragma once

#include <spdlog/logger.h>

#include <memory>
#include <string>

#include "daemon/config/config.hpp"

namespace roboclean::service {

// Creates the loggers (daemon, api, store, fleet, agents, backend, sensors) once.
void init_logging();
// Applies the levels of `settings` (again on every reload).
void apply_log_levels(const config::LogSettings& settings);
// The logger of a component; unknown names get the "daemon" logger.
std::shared_ptr<spdlog::logger> logger(const std::string& component);
bool logging_to_journal();

}  // namespace roboclean::service
