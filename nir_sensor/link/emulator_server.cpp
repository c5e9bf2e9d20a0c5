#include "nir_sensor/link/emulator_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "serial_link/pty.hpp"

namespace roboclean::nir {
Result<std::unique_ptr<EmulatorServer>> EmulatorServer::open_pty(NironeEmulator& emulator) {
  auto pty = open_pty_pair();
  if (!pty) return std::unexpected(pty.error());
  auto server =
      std::unique_ptr<EmulatorServer>(new EmulatorServer(emulator, pty->path, pty->master, true));
  server->slave_ = pty->slave;
  return server;
}

Result<std::unique_ptr<EmulatorServer>> EmulatorServer::listen(NironeEmulator& emulator,
                                                               const std::string& path) {
  sockaddr_un addr{};
  if (path.size() >= sizeof addr.sun_path) return fail(Errc::Invalid, path + ": path too long");
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(Errc::Io, std::string("socket: ") + std::strerror(errno));
  ::unlink(path.c_str());
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0) {
    int e = errno;
    ::close(fd);
    return fail(Errc::Io, path + ": " + std::strerror(e));
  }
  return std::unique_ptr<EmulatorServer>(new EmulatorServer(emulator, path, fd, false));
}

EmulatorServer::EmulatorServer(NironeEmulator& emulator, std::string path, int fd, bool is_pty)
    : emulator_(emulator), path_(std::move(path)), fd_(fd), is_pty_(is_pty) {
  if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) wake_[0] = wake_[1] = -1;
}

EmulatorServer::~EmulatorServer() {
  stop();
  if (client_ >= 0) ::close(client_);
  if (slave_ >= 0) ::close(slave_);
  if (fd_ >= 0) ::close(fd_);
  if (!is_pty_) ::unlink(path_.c_str());
  for (int w : wake_) {
    if (w >= 0) ::close(w);
  }
}

void EmulatorServer::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { serve(); });
}

void EmulatorServer::stop() {
  stop_ = true;
  if (wake_[1] >= 0) (void)!::write(wake_[1], "x", 1);
  if (thread_.joinable()) thread_.join();
}

void EmulatorServer::hang_up() {
  stop();
  if (is_pty_) {
    // Closing both ends removes the slave device: the client sees EIO, then ENOENT.
    if (slave_ >= 0) ::close(slave_);
    if (fd_ >= 0) ::close(fd_);
    slave_ = fd_ = -1;
    return;
  }
  int c = client_.exchange(-1);
  if (c >= 0) ::close(c);
  start();
}

bool EmulatorServer::pump(int fd) {
  char buf[1024];
  ssize_t n = ::read(fd, buf, sizeof buf);
  if (n < 0 && (errno == EINTR || errno == EAGAIN)) return true;
  if (n <= 0) return false;
  bytes_in_ += static_cast<uint64_t>(n);
  std::string reply = emulator_.feed({buf, static_cast<size_t>(n)});
  return reply.empty() || write_all(fd, reply);
}

void EmulatorServer::serve() {
  while (!stop_ && fd_ >= 0) {
    int stream = is_pty_ ? fd_ : client_.load();
    pollfd p[2] = {{wake_[0], POLLIN, 0}, {stream >= 0 ? stream : fd_, POLLIN, 0}};
    if (::poll(p, 2, 1000) <= 0) continue;
    if (p[0].revents != 0) {
      char drain[16];
      while (::read(wake_[0], drain, sizeof drain) > 0) {
      }
      continue;
    }
    if (p[1].revents == 0) continue;
    if (!is_pty_ && stream < 0) {
      int c = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) client_ = c;
      continue;
    }
    if (!pump(stream) && !is_pty_) {
      int c = client_.exchange(-1);
      if (c >= 0) ::close(c);
    }
  }
}

}  // namespace roboclean::nir
