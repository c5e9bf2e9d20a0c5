// A stand-in bluetoothd on a private bus: the org.bluez objects a BLE UART bridge shows
// (ObjectManager at /, Adapter1, Device1, GattService1, two GattCharacteristic1), with the UART
// forwarded to a NironeEmulator, and the failure modes of reference 2.7 on demand.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "base/time.hpp"
#include "nir_sensor/link/nirone_emulator.hpp"

namespace sdbus {
class IConnection;
class IObject;
}  // namespace sdbus

namespace roboclean::testing {

struct FakeBluezOptions {
  std::string address = "C0:FF:EE:00:00:01";
  uint16_t mtu = 23;  // the LE default: 20-byte writes, so chunking is exercised
  // The GATT objects appear this long after ServicesResolved turned true (bluez#1489).
  Duration gatt_delay{0};
  std::string service_uuid = "6E400001-B5A3-F393-E0A9-E50E24DCCA9E";  // BlueZ shows lower case;
  std::string rx_uuid = "6e400002-b5a3-f393-e0a9-e50e24dcca9e";       // the client must not care
  std::string tx_uuid = "6e400003-b5a3-f393-e0a9-e50e24dcca9e";
};

class FakeBluez {
 public:
  FakeBluez(const std::string& bus_address, nir::NironeEmulator& emulator,
            FakeBluezOptions options = {});
  ~FakeBluez();  // the name org.bluez goes away with the connection: a bluetoothd "crash"
  FakeBluez(const FakeBluez&) = delete;
  FakeBluez& operator=(const FakeBluez&) = delete;

  /// The next n Connect calls fail with this D-Bus error.
  void fail_next_connects(int n, std::string name, std::string message);
  /// The device object disappears (InterfacesRemoved), as a temporary device does.
  void remove_device();
  /// The notification session dies without any signal (peer reset, simpleble#490).
  void drop_notify_session();
  /// The radio link drops: Connected=false, ServicesResolved=false.
  void link_lost();

  int connect_calls() const;
  int start_notify_calls() const;
  int writes() const;
  size_t largest_write() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace roboclean::testing
