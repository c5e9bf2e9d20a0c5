// Builds a sensor's link and station settings from its configured entry: the one place that
// knows which Transport each `transport = "..."` word means.
#pragma once

#include <memory>
#include <string>

#include "base/clock.hpp"
#include "base/result.hpp"
#include "nir_sensor/station/sensor_config.hpp"
#include "nir_sensor/station/sensor_station.hpp"
#include "serial_link/byte_stream.hpp"

namespace roboclean::nir {

/// The link to sensor @p c, wrapped so that it reconnects with the entry's backoff.
/// @param emulator_path the pty of the sensor's emulator (emulated sensors only).
/// @returns Errc::Invalid when a real link has no (or a malformed) address.
Result<std::unique_ptr<Transport>> make_sensor_link(const AllergenSensorConfig& c,
                                                    const std::string& emulator_path,
                                                    const Clock& clock);

/// The station's settings of sensor @p c.
SensorStationConfig make_station_config(const AllergenSensorConfig& c);

}  // namespace roboclean::nir
