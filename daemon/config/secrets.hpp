// Secrets from systemd credentials ($CREDENTIALS_DIRECTORY/<name>) or from private files.
#pragma once

#include <string>

#include "base/result.hpp"
#include "daemon/config/config.hpp"

namespace roboclean::config {

// Reads the secret `ref` names. A file (not a credential) that fails check_private_file() is
// refused with its path, mode or owner named; a trailing newline is dropped. The value is never
// in an error.
Result<Secret> read_secret(const SecretRef& ref, const std::string& credentials_directory);

// Fails when `path` is not a regular file, can be read by group or others, or is owned by
// another user than the one we run as; the message names the file and the chmod/chown to run.
Result<void> check_private_file(const std::string& path);

}  // namespace roboclean::config
