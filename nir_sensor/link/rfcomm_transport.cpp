#include "nir_sensor/link/rfcomm_transport.hpp"

#include <bluetooth/bluetooth.h>
#include <bluetooth/rfcomm.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace roboclean::nir {
namespace {

Error connect_error(const RfcommAddress& a, int e) {
  std::string where = "rfcomm " + a.text();
  switch (e) {
    case EAFNOSUPPORT:
    case EPROTONOSUPPORT:
      return {Errc::Unsupported, where + ": no Bluetooth RFCOMM support in this kernel"};
    case ECONNREFUSED:
      return {Errc::Offline, fmt::format("{}: connection refused (nothing listening on channel {})",
                                         where, a.channel)};
    case EHOSTDOWN:
    case EHOSTUNREACH:
      return {Errc::Offline, where + ": host is down (out of range, off, or SPP not enabled)"};
    case ETIMEDOUT:
      return {Errc::Timeout, where + ": connect timed out"};
    case EACCES:
    case EPERM:
      return {Errc::Rejected, where + ": permission or security refusal: " + std::strerror(e)};
    default:
      return {Errc::Transport, where + ": " + std::strerror(e)};
  }
}

}  // namespace

std::string RfcommAddress::text() const {
  return fmt::format("{:02X}:{:02X}:{:02X}:{:02X}:{:02X}:{:02X} channel {}", bytes[0], bytes[1],
                     bytes[2], bytes[3], bytes[4], bytes[5], channel);
}

Result<RfcommAddress> parse_rfcomm_address(const std::string& address, int channel) {
  RfcommAddress a;
  if (channel < 1 || channel > 30) {
    return fail(Errc::Invalid, fmt::format("rfcomm channel {} is outside 1..30", channel));
  }
  a.channel = static_cast<uint8_t>(channel);
  auto bad = [&] {
    return fail(Errc::Invalid, "'" + address + "' is not a Bluetooth address AA:BB:CC:DD:EE:FF");
  };
  if (address.size() != 17) return bad();
  for (size_t i = 0; i < 6; ++i) {
    if (i > 0 && address[i * 3 - 1] != ':') return bad();
    unsigned v = 0;
    for (size_t k = 0; k < 2; ++k) {
      char c = address[i * 3 + k];
      int d = std::isxdigit(static_cast<unsigned char>(c))
                  ? (std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : (c | 0x20) - 'a' + 10)
                  : -1;
      if (d < 0) return bad();
      v = v * 16 + static_cast<unsigned>(d);
    }
    a.bytes[i] = static_cast<uint8_t>(v);
  }
  return a;
}

RfcommTransport::RfcommTransport(RfcommAddress address, const Clock& clock,
                                 Duration connect_timeout, Connector connector)
    : FdTransport(clock),
      address_(address),
      connect_timeout_(connect_timeout),
      connector_(connector ? std::move(connector) : Connector(rfcomm_connect)) {}

Result<int> RfcommTransport::connect_fd() {
  return connector_(address_, connect_timeout_);
}

Result<int> rfcomm_connect(const RfcommAddress& address, Duration timeout) {
  int fd = ::socket(AF_BLUETOOTH, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, BTPROTO_RFCOMM);
  if (fd < 0) return std::unexpected(connect_error(address, errno));
  sockaddr_rc addr{};
  addr.rc_family = AF_BLUETOOTH;
  for (size_t i = 0; i < 6; ++i)
    addr.rc_bdaddr.b[i] = address.bytes[5 - i];  // bdaddr_t is LSB first
  addr.rc_channel = address.channel;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    if (errno != EINPROGRESS) {
      int e = errno;
      ::close(fd);
      return std::unexpected(connect_error(address, e));
    }
    pollfd p{fd, POLLOUT, 0};
    int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
    int err = ETIMEDOUT;
    socklen_t len = sizeof err;
    if (r > 0) ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) {
      ::close(fd);
      return std::unexpected(connect_error(address, err));
    }
  }
  return fd;
}

}  // namespace roboclean::nir
