// Entry points of the `roboclean` command groups; each returns the process exit code.
#pragma once

#include <signal.h>

#include <string>

#include "agents/factory_map.hpp"
#include "base/result.hpp"
#include "daemon/cli/args.hpp"
#include "daemon/config/exit_codes.hpp"

namespace roboclean::cli {

using config::kExitCliUsage;
using config::kExitFailure;
using config::kExitOk;

int map_command(Args& args);
// A map file, read and parsed; errors name the file (map_command.cpp).
Result<FactoryMap> load_map(const std::string& path);
int scenario_command(Args& args);
int bench_command(Args& args);
int bench_urgent(Args& args);        // roboclean bench urgent
int bench_localisation(Args& args);  // roboclean bench localisation
int bench_serial(Args& args);        // roboclean bench serial
int bench_optimum(Args& args);       // roboclean bench optimum
int nir_command(Args& args);
int sim_command(Args& args);
int sim_valetudo(Args& args);  // roboclean sim valetudo
int sim_serial(Args& args);    // roboclean sim serial
// SIGINT and SIGTERM, blocked for sigwait(): call before any thread starts (sim_command.cpp).
sigset_t block_stop_signals();
int valetudo_command(Args& args);
int neato_serial_command(Args& args);  // roboclean neato-serial
// Operator commands over robocleand's control API (operator_command.cpp).
int status_command(Args& args);
int robots_command(Args& args);
int robot_command(Args& args);
int zones_command(Args& args);
int tasks_command(Args& args);
int alerts_command(Args& args);
// roboclean say "…" (say_command.cpp).
int say_command(Args& args);
// The hygiene record (record_command.cpp).
int record_command(Args& args);

// Prints the errors collected in `args` with the command's usage line; returns kExitCliUsage.
int usage_error(const Args& args, const char* usage);

}  // namespace roboclean::cli
