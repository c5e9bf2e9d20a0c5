// The two file operations every component needs, with errors that name the path.
#pragma once

#include <string>

#include "base/result.hpp"

namespace roboclean {

// Reads a whole file; Errc::Io names the path and the reason.
Result<std::string> read_text_file(const std::string& path);
// mkdir -p with `mode` for the directories made.
Result<void> make_directories(const std::string& path, unsigned mode);

}  // namespace roboclean
