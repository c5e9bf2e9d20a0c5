// The byte-stream port under the serial protocols (NIRONE sensors, the Neato console): a USB tty,
// a Unix socket, an RFCOMM socket or a BLE UART bridge.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "base/result.hpp"
#include "base/time.hpp"

namespace roboclean {

/// One bidirectional byte stream to a device.
///
/// Errors: Errc::Timeout when nothing arrived before the deadline (the link is still up);
/// Errc::Transport when the connection is lost, after which is_open() is false and the next
/// open() starts a new session; Errc::NotFound / Errc::Offline when open() cannot reach the peer.
/// Calls are made from one thread at a time.
class Transport {
 public:
  virtual ~Transport() = default;

  /// Connects (or reconnects); a no-op when already open.
  virtual Result<void> open() = 0;
  /// Drops the connection; safe to call when closed.
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  /// Writes every byte or fails.
  virtual Result<void> write(std::span<const uint8_t> bytes) = 0;
  /// Reads at least one byte and at most out.size(), waiting until @p deadline (monotonic) at
  /// the latest.
  /// A deadline in the past only returns what is already buffered.
  virtual Result<size_t> read(std::span<uint8_t> out, SteadyTime deadline) = 0;
  /// Counts successful opens, so a client can tell that it must re-send its configuration.
  virtual uint64_t session() const = 0;
  /// For logs and errors: "tty /dev/ttyACM0", "ble AA:BB:...".
  virtual std::string describe() const = 0;
};

}  // namespace roboclean
