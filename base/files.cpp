#include "base/files.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace roboclean {

Result<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(Errc::Io, fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return fail(Errc::Io, fmt::format("{}: read error", path));
  return text.str();
}

Result<void> make_directories(const std::string& path, unsigned mode) {
  std::filesystem::path p(path);
  std::filesystem::path so_far;
  for (const auto& part : p) {
    so_far /= part;
    if (::mkdir(so_far.c_str(), mode) != 0 && errno != EEXIST) {
      return fail(Errc::Io,
                  fmt::format("{}: cannot create: {}", so_far.string(), std::strerror(errno)));
    }
  }
  return {};
}

}  // namespace roboclean
