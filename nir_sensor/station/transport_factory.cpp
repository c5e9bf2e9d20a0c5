#include "nir_sensor/station/transport_factory.hpp"

#include <fmt/format.h>

#include "nir_sensor/link/ble_transport.hpp"
#include "nir_sensor/link/reconnect.hpp"
#include "nir_sensor/link/rfcomm_transport.hpp"
#include "serial_link/fd_transport.hpp"

namespace roboclean::nir {
namespace {

constexpr std::pair<SensorTransport, const char*> kTransportNames[] = {
    {SensorTransport::Emulated, "emulated"}, {SensorTransport::Tty, "serial"},
    {SensorTransport::UnixSocket, "unix"},   {SensorTransport::Ble, "ble"},
    {SensorTransport::Rfcomm, "rfcomm"},
};

}  // namespace

Result<SensorTransport> parse_sensor_transport(const std::string& word) {
  for (auto [t, name] : kTransportNames) {
    if (word == name) return t;
  }
  return fail(Errc::Invalid,
              fmt::format("\"{}\" is not ble, rfcomm, serial, unix or emulated", word));
}

const char* to_string(SensorTransport t) {
  for (auto [tt, name] : kTransportNames) {
    if (tt == t) return name;
  }
  return "?";
}

Result<std::unique_ptr<Transport>> make_sensor_link(const AllergenSensorConfig& c,
                                                    const std::string& emulator_path,
                                                    const Clock& clock) {
  std::unique_ptr<Transport> inner;
  switch (c.transport) {
    case SensorTransport::Emulated:
      inner = std::make_unique<TtyTransport>(emulator_path, clock);
      break;
    case SensorTransport::Tty:
      inner = std::make_unique<TtyTransport>(c.address, clock);
      break;
    case SensorTransport::UnixSocket:
      inner = std::make_unique<UnixSocketTransport>(c.address, clock);
      break;
    case SensorTransport::Ble: {
      BleConfig ble;
      ble.device_address = c.address;
      inner = std::make_unique<BleUartTransport>(ble, clock);
      break;
    }
    case SensorTransport::Rfcomm: {
      auto address = parse_rfcomm_address(c.address, c.rfcomm_channel);
      if (!address) return std::unexpected(address.error());
      inner = std::make_unique<RfcommTransport>(*address, clock);
      break;
    }
  }
  if (c.transport != SensorTransport::Emulated && c.address.empty()) {
    return fail(Errc::Invalid, fmt::format("{} link needs an address", to_string(c.transport)));
  }
  return std::make_unique<ReconnectingTransport>(std::move(inner), clock, c.backoff);
}

SensorStationConfig make_station_config(const AllergenSensorConfig& c) {
  SensorStationConfig s;
  s.name = c.name;
  s.robot = c.robot;
  s.fixed_zone = c.zone;
  s.link = c.link;
  s.references = c.references;
  s.white_check = c.white_check;
  s.warm_up =
      c.warm_up.value_or(c.transport == SensorTransport::Emulated ? Duration{0} : kDefaultWarmUp);
  s.quality = c.quality;
  s.detector.consecutive = c.consecutive;
  s.detector.allergens = c.allergens;
  s.detector.min_score = c.min_score;
  s.scan_interval = c.scan_interval;
  return s;
}

}  // namespace roboclean::nir
