// A BLE "UART" GATT bridge through BlueZ's D-Bus API (sdbus-c++ 1.2): one write characteristic
// (host -> sensor) and one notify characteristic (sensor -> host), Nordic UART Service by default.
#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

#include "base/executor.hpp"
#include "serial_link/byte_stream.hpp"

namespace sdbus {
class IConnection;
class Message;
}  // namespace sdbus

namespace roboclean::nir {

struct BleConfig {
  std::string device_address;  // Device1.Address, "AA:BB:CC:DD:EE:FF"
  std::string adapter = "hci0";
  std::string service_uuid = "6e400001-b5a3-f393-e0a9-e50e24dcca9e";
  std::string write_uuid = "6e400002-b5a3-f393-e0a9-e50e24dcca9e";   // NUS RX: we write here
  std::string notify_uuid = "6e400003-b5a3-f393-e0a9-e50e24dcca9e";  // NUS TX: it notifies here
  std::string bus_address;          // empty: the system bus (production); tests pass a private bus
  Duration connect_timeout{20000};  // Connect + ServicesResolved + the characteristics
  Duration call_timeout{5000};
  int connect_attempts = 3;  // le-connection-abort-by-local / InProgress are retried at once
  std::string write_type = "command";  // WriteValue "type": write without response
};

/// Errors name the BlueZ error verbatim ("org.bluez.Error.Failed: le-connection-abort-by-local").
/// Connection loss is noticed from Device1.Connected=false, InterfacesRemoved of the device or
/// its characteristics (stale objects), and org.bluez losing its owner (bluetoothd restart);
/// a notification session that silently died shows as read timeouts, which the protocol client
/// turns into close() + open(), i.e. a fresh Connect and StartNotify.
class BleUartTransport final : public Transport {
 public:
  BleUartTransport(BleConfig config, const Clock& clock);
  ~BleUartTransport() override;
  BleUartTransport(const BleUartTransport&) = delete;
  BleUartTransport& operator=(const BleUartTransport&) = delete;

  Result<void> open() override;
  void close() override;
  bool is_open() const override;
  Result<void> write(std::span<const uint8_t> bytes) override;
  Result<size_t> read(std::span<uint8_t> out, SteadyTime deadline) override;
  uint64_t session() const override { return session_; }
  std::string describe() const override { return "ble " + config_.device_address; }

  /// Payload bytes per WriteValue (the characteristic's MTU minus the 3-byte ATT header).
  size_t chunk_size() const { return chunk_; }

 private:
  struct Paths;
  Result<void> ensure_bus();
  Result<void> open_once();
  Result<bool> find_objects(Paths& out, bool& connected, bool& resolved);
  void on_signal(sdbus::Message& msg);
  void mark_lost(const std::string& why);
  Result<void> lost_error();

  BleConfig config_;
  const Clock& clock_;
  std::unique_ptr<sdbus::IConnection> bus_;
  std::unique_ptr<Paths> paths_;
  size_t chunk_ = 20;
  uint64_t session_ = 0;

  mutable std::mutex mutex_;  // guards what the D-Bus thread touches below
  std::condition_variable cv_;
  std::deque<uint8_t> rx_;
  bool open_ = false;
  bool lost_ = false;
  bool resolved_ = false;
  bool connected_ = false;
  uint64_t object_events_ = 0;
  std::string lost_reason_;
  std::string bluez_owner_;
  std::string device_path_;
  std::string notify_path_;
};

}  // namespace roboclean::nir
