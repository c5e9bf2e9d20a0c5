// Transports that end in one stream file descriptor: a tty, a Unix socket, an RFCOMM socket.
#pragma once

#include <functional>
#include <string>

#include "base/executor.hpp"
#include "serial_link/byte_stream.hpp"

namespace roboclean {

/// A Transport over a stream fd. Subclasses only say how to obtain the connected fd.
class FdTransport : public Transport {
 public:
  explicit FdTransport(const Clock& clock) : clock_(clock) {}
  ~FdTransport() override;
  FdTransport(const FdTransport&) = delete;
  FdTransport& operator=(const FdTransport&) = delete;

  Result<void> open() override;
  void close() override;
  bool is_open() const override { return fd_ >= 0; }
  Result<void> write(std::span<const uint8_t> bytes) override;
  Result<size_t> read(std::span<uint8_t> out, SteadyTime deadline) override;
  uint64_t session() const override { return session_; }

 protected:
  /// Returns a connected, non-blocking fd, or the reason none could be made.
  virtual Result<int> connect_fd() = 0;
  const Clock& clock() const { return clock_; }

 private:
  Result<void> lost(const std::string& why);

  const Clock& clock_;
  int fd_ = -1;
  bool is_socket_ = false;
  uint64_t session_ = 0;
};

/// USB CDC-ACM (or USB-serial UART): termios raw, 115200 8N1, no flow control, DTR/RTS up.
class TtyTransport final : public FdTransport {
 public:
  TtyTransport(std::string path, const Clock& clock) : FdTransport(clock), path_(std::move(path)) {}
  std::string describe() const override { return "tty " + path_; }

 protected:
  Result<int> connect_fd() override;

 private:
  std::string path_;
};

/// A Unix stream socket (the emulator's --listen mode; also a serial-over-socket bridge).
class UnixSocketTransport final : public FdTransport {
 public:
  UnixSocketTransport(std::string path, const Clock& clock)
      : FdTransport(clock), path_(std::move(path)) {}
  std::string describe() const override { return "unix " + path_; }

 protected:
  Result<int> connect_fd() override;

 private:
  std::string path_;
};

/// Puts a tty fd in raw 115200 8N1 mode (shared by the transport and the emulator's pty).
Result<void> make_raw_tty(int fd, const std::string& what);

/// Opens @p path as a raw, non-blocking tty with DTR and RTS up; errors start with @p what.
Result<int> open_raw_tty(const std::string& path, const std::string& what);

}  // namespace roboclean
