#include "serial_link/fd_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "serial_link/poll_timeout.hpp"

namespace roboclean {
namespace {

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

FdTransport::~FdTransport() {
  close();
}

Result<void> FdTransport::open() {
  if (fd_ >= 0) return {};
  auto fd = connect_fd();
  if (!fd) return std::unexpected(fd.error());
  fd_ = *fd;
  struct stat st {};
  is_socket_ = ::fstat(fd_, &st) == 0 && S_ISSOCK(st.st_mode);
  ++session_;
  return {};
}

void FdTransport::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Result<void> FdTransport::lost(const std::string& why) {
  close();
  return fail(Errc::Transport, describe() + ": connection lost: " + why);
}

Result<void> FdTransport::write(std::span<const uint8_t> bytes) {
  if (fd_ < 0) return fail(Errc::Transport, describe() + ": not open");
  size_t done = 0;
  while (done < bytes.size()) {
    // send() with MSG_NOSIGNAL so a vanished socket peer is an error, not a SIGPIPE.
    ssize_t n = is_socket_ ? ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL)
                           : ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      // The peer is not draining; a full second of back-pressure means it is gone.
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, 1000) <= 0 || (p.revents & (POLLERR | POLLHUP)) != 0) {
        return lost("write blocked");
      }
      continue;
    }
    return lost(n == 0 ? "write returned 0" : errno_text());
  }
  return {};
}

Result<size_t> FdTransport::read(std::span<uint8_t> out, SteadyTime deadline) {
  if (fd_ < 0) return fail(Errc::Transport, describe() + ": not open");
  if (out.empty()) return size_t{0};
  for (;;) {
    pollfd p{fd_, POLLIN, 0};
    int r = ::poll(&p, 1, poll_timeout_ms(clock_, deadline));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return std::unexpected(lost(errno_text()).error());
    if (r == 0) return fail(Errc::Timeout, describe() + ": no data before the deadline");
    ssize_t n = ::read(fd_, out.data(), out.size());
    if (n > 0) return static_cast<size_t>(n);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    // EOF on a socket, EIO on a tty whose other side went away.
    return std::unexpected(lost(n == 0 ? "end of stream" : errno_text()).error());
  }
}

Result<void> make_raw_tty(int fd, const std::string& what) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) return fail(Errc::Io, what + ": tcgetattr: " + errno_text());
  ::cfmakeraw(&t);
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  t.c_cflag |= CS8 | CLOCAL | CREAD;
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, B115200);
  ::cfsetospeed(&t, B115200);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    return fail(Errc::Io, what + ": tcsetattr: " + errno_text());
  }
  return {};
}

Result<int> open_raw_tty(const std::string& path, const std::string& what) {
  int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return fail(errno == ENOENT ? Errc::NotFound : Errc::Offline, what + ": open: " + errno_text());
  }
  if (!::isatty(fd)) {
    ::close(fd);
    return fail(Errc::Invalid, what + ": not a terminal");
  }
  if (auto raw = make_raw_tty(fd, what); !raw) {
    ::close(fd);
    return std::unexpected(raw.error());
  }
  // DTR and RTS asserted, as the public drivers open the CDC-ACM port; a pty has no modem lines.
  int lines = TIOCM_DTR | TIOCM_RTS;
  (void)::ioctl(fd, TIOCMBIS, &lines);
  ::tcflush(fd, TCIOFLUSH);
  return fd;
}

Result<int> TtyTransport::connect_fd() {
  return open_raw_tty(path_, describe());
}

Result<int> UnixSocketTransport::connect_fd() {
  sockaddr_un addr{};
  if (path_.size() >= sizeof addr.sun_path)
    return fail(Errc::Invalid, describe() + ": path too long");
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path_.c_str(), path_.size() + 1);
  int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(Errc::Io, describe() + ": socket: " + errno_text());
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    int e = errno;
    ::close(fd);
    return fail(e == ENOENT ? Errc::NotFound : Errc::Offline,
                describe() + ": connect: " + std::strerror(e));
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
  return fd;
}

}  // namespace roboclean
