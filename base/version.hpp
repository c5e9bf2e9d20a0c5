// The project's version, from CMake's project(VERSION): the only place it is written down.
#pragma once

#include <string_view>

namespace roboclean {

/// "MAJOR.MINOR.PATCH" of this build.
std::string_view version();

}  // namespace roboclean
