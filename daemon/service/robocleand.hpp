// The robocleand service: command line, startup, main loop, reload and stop.
#pragma once

namespace roboclean::service {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 64;   // EX_USAGE
inline constexpr int kExitConfig = 78;  // EX_CONFIG: RestartPreventExitStatus=78 in the unit

int robocleand_main(int argc, char** argv);

}  // namespace roboclean::service
