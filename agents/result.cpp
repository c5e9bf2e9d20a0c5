#include "agents/result.hpp"

#include "agents/geometry.hpp"

namespace roboclean {

const char* to_string(Errc code) {
  switch (code) {
    case Errc::Invalid: return "invalid";
    case Errc::NotFound: return "not found";
    case Errc::Offline: return "offline";
    case Errc::Rejected: return "rejected";
    case Errc::NotOnBase: return "not on charge base";
    case Errc::Unsupported: return "unsupported";
    case Errc::Transport: return "transport";
    case Errc::Protocol: return "protocol";
    case Errc::Timeout: return "timeout";
    case Errc::Io: return "io";
  }
  return "unknown";
}

std::string to_string(Cell c) { return "(" + std::to_string(c.x) + "," + std::to_string(c.y) + ")"; }

std::string to_string(const Rect& r) {
  return std::to_string(r.x0) + " " + std::to_string(r.y0) + " " + std::to_string(r.x1) + " " +
         std::to_string(r.y1);
}

}  // namespace roboclean
