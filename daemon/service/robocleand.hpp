// The robocleand service: command line, startup, main loop, reload and stop.
#pragma once

#include "daemon/config/exit_codes.hpp"

namespace roboclean::service {

using config::kExitConfig;
using config::kExitDataCorrupt;
using config::kExitFailure;
using config::kExitOk;
using config::kExitUsage;

int robocleand_main(int argc, char** argv);

}  // namespace roboclean::service
