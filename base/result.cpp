#include "base/result.hpp"

namespace roboclean {

const char* to_string(Errc code) {
  switch (code) {
    case Errc::Invalid:
      return "invalid";
    case Errc::NotFound:
      return "not found";
    case Errc::Offline:
      return "offline";
    case Errc::Rejected:
      return "rejected";
    case Errc::NotOnBase:
      return "not on charge base";
    case Errc::Unsupported:
      return "unsupported";
    case Errc::Transport:
      return "transport";
    case Errc::Protocol:
      return "protocol";
    case Errc::Timeout:
      return "timeout";
    case Errc::Io:
      return "io";
  }
  return "unknown";
}

}  // namespace roboclean
