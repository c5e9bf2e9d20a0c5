// Pseudo-terminals for the device emulators: the slave end is what a client opens, as it would
// open /dev/ttyACM0.
#pragma once

#include <string>

#include "base/result.hpp"

namespace roboclean {

struct PtyPair {
  int master = -1;
  int slave = -1;    // kept open by the emulator, so the pty outlives a client that closes it
  std::string path;  // the slave's device path
};

/// A new pty whose slave end is already raw 115200 8N1, so nothing is echoed or translated
/// before a client configures it.
Result<PtyPair> open_pty_pair();

/// Closes both ends; the slave device disappears (a client reading it sees EIO, then ENOENT).
void close_pty_pair(PtyPair& pty);

/// Writes all of @p data to @p fd (blocking or not), or returns false when the peer is gone.
bool write_all(int fd, const std::string& data);

}  // namespace roboclean
