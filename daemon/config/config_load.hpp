// Reading robocleand's configuration: the main file, then conf.d/*.toml drop-ins in lexical
// order (later files override scalar keys and merge tables; [[zones]] and [[sensors]] entries
// merge by id), then validation of the whole into a DaemonConfig with every error collected.
#pragma once

#include <toml++/toml.h>

#include <optional>
#include <string>

#include "base/result.hpp"
#include "daemon/config/config.hpp"
#include "daemon/config/toml_errors.hpp"

namespace roboclean::config {

// The systemd-provided directories (systemd.exec(5)), injected for tests.
struct Environment {
  std::string state_directory;
  std::string logs_directory;
  std::string credentials_directory;
  std::string runtime_directory;
  static Environment from_process();
};

struct LoadOptions {
  std::string path = kDefaultConfigPath;
  std::optional<std::string> dropin_dir;  // default: conf.d next to the main file
  Environment env;
};

// Errc::Invalid with one "file:line:column: key: reason" line per problem.
Result<DaemonConfig> load_config(const LoadOptions& options);

// The main file and the drop-ins merged into one document; nodes keep their file and position.
Result<toml::table> read_merged(const LoadOptions& options, std::vector<std::string>& files);

// Validates a merged document (exposed for tests).
DaemonConfig parse_config(const toml::table& root, const Environment& env, ErrorList& errors);

// A redacted summary for --check-config and the startup log.
std::string describe(const DaemonConfig& config);

}  // namespace roboclean::config
