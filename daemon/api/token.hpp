// The control API's bearer token: made on first start (32 random bytes, hex) in the state
// directory with mode 0640, so the service group (the admins) can read it; never logged.
#pragma once

#include <string>

#include "base/result.hpp"

namespace roboclean::api {

// Reads the token at `path`, creating it first when there is none.
Result<std::string> ensure_api_token(const std::string& path);
// Reads a token file (for the CLI); the error names the path.
Result<std::string> read_api_token(const std::string& path);
}  // namespace roboclean::api
