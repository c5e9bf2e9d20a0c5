// Entry points of the `roboclean` command groups; each returns the process exit code.
#pragma once

#include "daemon/cli/args.hpp"

namespace roboclean::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

int map_command(Args& args);
int scenario_command(Args& args);
int bench_command(Args& args);
int nir_command(Args& args);
int sim_command(Args& args);
// Operator commands over robocleand's control API (operator_command.cpp).
int status_command(Args& args);
int robots_command(Args& args);
int zones_command(Args& args);
int tasks_command(Args& args);
int alerts_command(Args& args);

// Prints the errors collected in `args` with the command's usage line; returns kExitUsage.
int usage_error(const Args& args, const char* usage);

}  // namespace roboclean::cli
