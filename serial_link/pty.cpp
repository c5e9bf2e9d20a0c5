#include "serial_link/pty.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "serial_link/fd_transport.hpp"

namespace roboclean {

Result<PtyPair> open_pty_pair() {
  PtyPair pty;
  pty.master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (pty.master < 0) return fail(Errc::Io, std::string("posix_openpt: ") + std::strerror(errno));
  char name[128] = {};
  if (::grantpt(pty.master) != 0 || ::unlockpt(pty.master) != 0 ||
      ::ptsname_r(pty.master, name, sizeof name) != 0) {
    std::string why = std::strerror(errno);
    close_pty_pair(pty);
    return fail(Errc::Io, "pty setup: " + why);
  }
  pty.path = name;
  pty.slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (pty.slave < 0) {
    std::string why = std::strerror(errno);
    close_pty_pair(pty);
    return fail(Errc::Io, std::string(name) + ": " + why);
  }
  if (auto raw = make_raw_tty(pty.slave, name); !raw) {
    close_pty_pair(pty);
    return std::unexpected(raw.error());
  }
  return pty;
}

void close_pty_pair(PtyPair& pty) {
  if (pty.slave >= 0) ::close(pty.slave);
  if (pty.master >= 0) ::close(pty.master);
  pty.slave = pty.master = -1;
}

bool write_all(int fd, const std::string& data) {
  size_t done = 0;
  while (done < data.size()) {
    ssize_t n = ::send(fd, data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == ENOTSOCK) n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) {
      pollfd p{fd, POLLOUT, 0};
      ::poll(&p, 1, 100);
      continue;
    }
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace roboclean
