// One NIRONE sensor as a [[sensors]] entry of the config describes it: light enough for
// the config headers (no pipeline, no threads).
#pragma once

#include <optional>
#include <set>
#include <string>

#include "agents/task.hpp"
#include "base/result.hpp"
#include "nir_sensor/link/reconnect.hpp"
#include "nir_sensor/station/sensor_station.hpp"

namespace roboclean::nir {

/// The lamp warm-up a real sensor waits when the config gives none. The NIRONE's own figure is
/// not public (its `Lt` command reports one); a minute is a cautious guess for a tungsten lamp.
inline constexpr Duration kDefaultWarmUp{60'000};

enum class SensorTransport : uint8_t { Emulated, Tty, UnixSocket, Ble, Rfcomm };
Result<SensorTransport> parse_sensor_transport(const std::string& word);
const char* to_string(SensorTransport t);

/// One sensor, as a [[sensors]] entry of robocleand's config describes it.
struct AllergenSensorConfig {
  std::string name;
  SensorTransport transport = SensorTransport::Emulated;
  std::string address;  ///< tty or socket path, BLE or RFCOMM device address; unused if emulated
  int rfcomm_channel = 1;
  std::optional<RobotId> robot;  ///< the robot carrying it ...
  std::optional<ZoneId> zone;    ///< ... or the fixed zone it watches
  std::string model_path;        ///< an allergen-model.json
  int consecutive = 3;           ///< M
  std::set<std::string> allergens{"peanut_flour", "wheat_flour", "milk_powder"};
  double min_score = 0.0;
  std::optional<int32_t> priority;   ///< of this sensor's tasks; else the pipeline's
  std::optional<Duration> deadline;  ///< likewise
  Duration scan_interval{1000};
  NironeConfig link;
  ReferencePolicy references;
  WhiteCheck white_check;
  QualityLimits quality;
  BackoffPolicy backoff;
  /// Lamp warm-up before the first reference or scan of a link session; unset: kDefaultWarmUp
  /// for a real sensor, none for an emulated one (its lamp is ready at once).
  std::optional<Duration> warm_up;
  /// How this installation puts the white reference tile under a real sensor (a tile on the
  /// robot's base, a shutter). Without one a real sensor cannot be calibrated and its station
  /// reports that on every step. Emulated sensors use the emulator's tile.
  WhiteTarget white_tile;
  /// A robot-mounted sensor whose robot's charge base carries the white tile: references are
  /// taken only while the robot is docked (ignored when white_tile is set or emulated).
  bool white_tile_on_base = false;
  /// Emulated only: a config/nir library directory (materials.csv); the built-in floor dust and
  /// white reference are added to it. Empty: the built-in library alone.
  std::string emulator_library;
  /// Noise of one raw reading, as a fraction of the white peak; the emulator divides it by the
  /// square root of the averaging the client sets. The config/nir model's unknown-material
  /// limits come from spectra with 0.002 absorbance noise, so scans must stay below that.
  double emulator_noise = 0.0005;
  uint64_t emulator_seed = 1;
};

}  // namespace roboclean::nir
