// The exit codes of roboclean and robocleand, in one place: systemd's unit and scripts read them.
#pragma once

namespace roboclean::config {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitCliUsage = 2;  // roboclean: a wrong command line, as most CLI tools
inline constexpr int kExitUsage = 64;    // EX_USAGE: robocleand's wrong command line
inline constexpr int kExitConfig = 78;   // EX_CONFIG: RestartPreventExitStatus=78 in the unit
// EX_DATAERR: the database is corrupt; a restart cannot help, so the unit does not restart on it
// either (RestartPreventExitStatus=78 65), and the journal says which file and what to do.
inline constexpr int kExitDataCorrupt = 65;

}  // namespace roboclean::config
