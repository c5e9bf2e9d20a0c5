// Running the real binaries from tests.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace roboclean::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

inline CommandResult run_command(const std::string& command) {
  std::string cmd = command + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return {};
  CommandResult r;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string roboclean_binary() { return std::string(ROBOCLEAN_BINARY_DIR) + "/daemon/roboclean"; }
inline std::string source_path(const std::string& relative) {
  return std::string(ROBOCLEAN_SOURCE_DIR) + "/" + relative;
}

}  // namespace roboclean::testing
