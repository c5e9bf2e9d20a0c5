// spdlog loggers per component: to the journal when systemd gave us a journal stream
// ($JOURNAL_STREAM), to stderr otherwise. (Allergen hits also go to <logs_dir>/allergens.jsonl,
// written by the allergen pipeline.)
#pragma once

#include <spdlog/logger.h>

#include <map>
#include <memory>
#include <string>

namespace roboclean {

// Creates the loggers (daemon, api, store, fleet, agents, backend, sensors) once.
void init_logging();
// Sets every logger to `level` ("info", "debug", ...) except those named in `components`
// (again on every reload).
void apply_log_levels(const std::string& level,
                      const std::map<std::string, std::string>& components);
// The logger of a component; unknown names get the "daemon" logger.
std::shared_ptr<spdlog::logger> logger(const std::string& component);
bool logging_to_journal();

}  // namespace roboclean
