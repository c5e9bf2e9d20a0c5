// The exit codes of roboclean and robocleand, in one place: systemd's unit and scripts read them.
#pragma once

namespace roboclean::config {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitCliUsage = 2;  // roboclean: a wrong command line, as most CLI tools
inline constexpr int kExitUsage = 64;    // EX_USAGE: robocleand's wrong command line
inline constexpr int kExitConfig = 78;   // EX_CONFIG: RestartPreventExitStatus=78 in the unit

}  // namespace roboclean::config
