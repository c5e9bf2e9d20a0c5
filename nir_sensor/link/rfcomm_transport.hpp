// Classic Bluetooth SPP over an RFCOMM socket.
//
// Why a raw AF_BLUETOOTH socket rather than a BlueZ Profile1 object: the sensor bridges we target
// are SPP modules on a fixed, configured channel, so the SDP lookup Profile1 does for us buys
// nothing, while Profile1 needs an exported D-Bus object, RegisterProfile on every bluetoothd
// restart and an fd handed over in a callback on the D-Bus thread. The socket gives the same
// stream fd with none of that. Pairing and trust are still bluetoothd's business (done once with
// bluetoothctl); the daemon needs AF_BLUETOOTH in RestrictAddressFamilies (conventions 2.6).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include "serial_link/fd_transport.hpp"

namespace roboclean::nir {

struct RfcommAddress {
  std::array<uint8_t, 6> bytes{};  // as written, most significant first: AA:BB:CC:DD:EE:FF
  uint8_t channel = 1;
  std::string text() const;
};

/// Parses "AA:BB:CC:DD:EE:FF" and a channel 1..30.
Result<RfcommAddress> parse_rfcomm_address(const std::string& address, int channel);

class RfcommTransport final : public FdTransport {
 public:
  /// How a connected stream fd is made; replaced in tests, which cannot have a radio.
  using Connector = std::function<Result<int>(const RfcommAddress&, Duration timeout)>;

  RfcommTransport(RfcommAddress address, const Clock& clock,
                  Duration connect_timeout = Duration{10000}, Connector connector = {});
  std::string describe() const override { return "rfcomm " + address_.text(); }

 protected:
  Result<int> connect_fd() override;

 private:
  RfcommAddress address_;
  Duration connect_timeout_;
  Connector connector_;
};

/// The real connector: socket(AF_BLUETOOTH, SOCK_STREAM, BTPROTO_RFCOMM) and a bounded connect.
Result<int> rfcomm_connect(const RfcommAddress& address, Duration timeout);

}  // namespace roboclean::nir
