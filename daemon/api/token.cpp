#include "daemon/api/token.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/files.hpp"

namespace roboclean::api {

Result<std::string> read_api_token(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return std::unexpected(text.error());
  std::string token = *text;
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r'))
    token.pop_back();
  if (token.empty()) return fail(Errc::Invalid, fmt::format("{}: the token file is empty", path));
  return token;
}

Result<std::string> ensure_api_token(const std::string& path) {
  if (::access(path.c_str(), F_OK) == 0) return read_api_token(path);
  unsigned char bytes[32];
  if (::getrandom(bytes, sizeof bytes, 0) != ssize_t(sizeof bytes)) {
    return fail(Errc::Io, fmt::format("getrandom: {}", std::strerror(errno)));
  }
  std::string token;
  for (unsigned char b : bytes)
    token += fmt::format("{:02x}", b);
  std::string tmp = path + ".new";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640);
  if (fd < 0) return fail(Errc::Io, fmt::format("{}: {}", tmp, std::strerror(errno)));
  std::string line = token + "\n";
  bool ok = ::write(fd, line.data(), line.size()) == ssize_t(line.size()) &&
            ::fchmod(fd, 0640) == 0 && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    return fail(Errc::Io,
                fmt::format("{}: cannot write the API token: {}", path, std::strerror(errno)));
  }
  return token;
}

}  // namespace roboclean::api
