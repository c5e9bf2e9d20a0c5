// What a SIGHUP may change: one table of every setting of DaemonConfig, saying whether the
// running service applies it live or reads it only at start, and the diff of two configs by it.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/config.hpp"

namespace roboclean::service {

/// How a changed setting takes effect.
enum class Apply : uint8_t {
  Restart,          ///< read once at start: a change waits for the next restart
  Config,           ///< read from the running config when needed: nothing to do
  LogLevels,        ///< apply_log_levels()
  Zones,            ///< the fleet's zones are added and removed
  Planner,          ///< the planner is configured again (schedule, ad hoc tasks)
  DefaultDeadline,  ///< the controller's deadline for API tasks
};

/// One row of the table: a setting group as an operator writes it in the TOML file.
struct ReloadSetting {
  std::string_view key;  ///< e.g. "backend.neato", "api.static_dir", "log.level"
  Apply apply;
  /// Whether the group differs between the running and the fresh config.
  std::function<bool(const config::DaemonConfig& running, const config::DaemonConfig& fresh)>
      changed;
  /// Copies the group's running value into `fresh`.
  std::function<void(config::DaemonConfig& fresh, const config::DaemonConfig& running)> keep;
};

/// Every setting of DaemonConfig, in the order of the example config files.
std::span<const ReloadSetting> reload_table();

/// What a reload does: the changed keys, by how they take effect.
struct ReloadPlan {
  std::vector<std::string> applied;         ///< live settings that changed
  std::vector<std::string> restart_needed;  ///< restart-only settings that changed
  uint32_t steps = 0;                       ///< bit per Apply value of `applied`

  bool needs(Apply step) const { return (steps & (1u << unsigned(step))) != 0; }
  bool empty() const { return applied.empty() && restart_needed.empty(); }
};

/// The diff of two configs by reload_table(); pure.
ReloadPlan plan_reload(const config::DaemonConfig& running, const config::DaemonConfig& fresh);

/// Puts the running values of the restart-only settings into `fresh`, so that the config kept
/// after a reload says what is in effect (and the next reload reports them again).
void keep_restart_settings(config::DaemonConfig& fresh, const config::DaemonConfig& running);

}  // namespace roboclean::service
