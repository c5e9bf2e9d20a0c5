// Errors as values at every module boundary.
#pragma once

#include <expected>
#include <string>
#include <utility>

namespace roboclean {

enum class Errc {
  Invalid,      // bad input: a parse error, an impossible zone
  NotFound,     // unknown robot, zone or task
  Offline,      // robot not reachable right now
  Rejected,     // robot refused the command (busy, battery too low, out of service)
  NotOnBase,    // command needs the robot on its charge base
  Unsupported,  // robot or backend cannot do this
  Transport,    // network, TLS, serial or D-Bus failure
  Protocol,     // peer answered something we cannot understand
  Timeout,
  Io,
};

struct Error {
  Errc code = Errc::Invalid;
  std::string message;
};

template <class T>
using Result = std::expected<T, Error>;

inline std::unexpected<Error> fail(Errc code, std::string message) {
  return std::unexpected(Error{code, std::move(message)});
}

const char* to_string(Errc code);

}  // namespace roboclean
