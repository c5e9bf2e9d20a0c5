#include "base/version.hpp"

// Defined for this file only (agents/CMakeLists.txt), so a new version rebuilds one file.
#ifndef ROBOCLEAN_VERSION
#error "ROBOCLEAN_VERSION must come from CMake's project(VERSION)"
#endif

namespace roboclean {

std::string_view version() {
  return ROBOCLEAN_VERSION;
}

}  // namespace roboclean
