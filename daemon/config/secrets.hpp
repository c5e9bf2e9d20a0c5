// Secrets from systemd credentials ($CREDENTIALS_DIRECTORY/<name>) or from private files.
#pragma once

#include <string>

#include "base/result.hpp"
#include "daemon/config/config.hpp"

namespace roboclean::config {

// Reads the secret `ref` names. A file (not a credential) readable by group or others is refused
// with its path and mode named; a trailing newline is dropped. The value is never in an error.
Result<Secret> read_secret(const SecretRef& ref, const std::string& credentials_directory);

// Fails when `path` can be read by group or others.
Result<void> check_private_file(const std::string& path);

}  // namespace roboclean::config
