// One NIRONE sensor's measuring loop: references, scan, calibrate, quality gates, classify,
// consecutive-positive detection, hits. It owns the link (a Transport and the protocol client)
// and runs either step by step (tests, virtual time) or on a worker thread of its own, so a slow
// or dead sensor never blocks the agents' executor.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "base/executor.hpp"
#include "base/result.hpp"
#include "nir_sensor/link/allergen_detector.hpp"
#include "nir_sensor/link/nirone_client.hpp"
#include "nir_sensor/spectral/allergen_model.hpp"
#include "nir_sensor/spectral/references.hpp"

namespace roboclean::nir {

struct SensorStationConfig {
  std::string name = "nir-1";
  std::optional<RobotId> robot;      ///< the robot carrying the sensor, if any
  std::optional<ZoneId> fixed_zone;  ///< a sensor over a fixed spot (a line, a hopper)
  NironeConfig link;
  ReferencePolicy references;
  WhiteCheck white_check;
  QualityLimits quality;
  AllergenDetectorConfig detector;
  Duration scan_interval{1000};  ///< worker thread: pause between two steps
  /// Lamp warm-up: after the lamp is switched on at the start of a link session, no reference
  /// or scan until this has passed (the lamp's output and spectrum settle meanwhile).
  Duration warm_up{0};
};

/// Presents (true) or withdraws (false) the white reference tile under the sensor. How depends
/// on the installation (a tile on the robot's base, a shutter, an operator); the emulator has
/// NironeEmulator::set_white_tile.
using WhiteTarget = std::function<Result<void>(bool present)>;
/// The zone the sensor's robot is cleaning now, or nothing (travelling, docked).
using ZoneSource = std::function<std::optional<ZoneId>()>;

struct StationCounters {
  uint64_t steps = 0;
  uint64_t scans = 0;       ///< samples scanned and classified
  uint64_t references = 0;  ///< dark + white pairs taken
  uint64_t rejected = 0;    ///< scans refused by a quality gate
  uint64_t unknown = 0;     ///< classified, but beyond every class's limits
  uint64_t positives = 0;   ///< classified as one of the detector's allergens
  uint64_t errors = 0;      ///< link, protocol or pipeline errors
  uint64_t hits = 0;
  uint64_t white_refused = 0;       ///< new white references refused by the white check
  uint64_t drift_checks = 0;        ///< white-tile scans under the current references
  uint64_t drift_rereferences = 0;  ///< ... that found drift and asked for new references
  bool warming_up = false;          ///< the lamp is warming up: no scans yet
  Duration warm_up_remaining{0};
  std::map<std::string, uint64_t> labels;  ///< scans by classified label ("unknown" included)
};

/// What one step did.
struct StepReport {
  enum class Kind : uint8_t { Classified, Rejected, Error, WarmingUp };
  Kind kind = Kind::Error;
  bool referenced = false;  ///< dark/white references were (re)taken in this step
  std::optional<Classification> classification;
  std::optional<AllergenHit> hit;
  std::string message;  ///< the error or the quality gate's reason
};

/// A hit plus when (steady clock) the scan that completed it had been read off the sensor, for
/// the scan-to-task latency figure.
struct StationHit {
  AllergenHit hit;
  std::chrono::steady_clock::time_point scanned;
  /// The evidence kept with the alert: the scan that completed the run as absorbance on the
  /// sensor's wavelengths, its classification, and the limits of the class it matched.
  Spectrum absorbance;
  Classification classification;
  std::optional<ClassInfo> limits;
};

class SensorStation {
 public:
  using HitCallback = std::function<void(const StationHit&)>;
  using LogCallback = std::function<void(const std::string&)>;

  /// @p transport is usually a ReconnectingTransport. @p clock stamps scans and ages references.
  SensorStation(SensorStationConfig config, std::unique_ptr<Transport> transport,
                const Clock& clock, std::shared_ptr<const AllergenModel> model, WhiteTarget white,
                ZoneSource zone = {});
  ~SensorStation();
  SensorStation(const SensorStation&) = delete;
  SensorStation& operator=(const SensorStation&) = delete;

  /// Called on the thread that runs the station (the worker, or the caller of step()).
  void on_hit(HitCallback cb) { on_hit_ = std::move(cb); }
  /// Errors and rejections, one line each, prefixed with the sensor's name.
  void on_log(LogCallback cb) { on_log_ = std::move(cb); }

  /// One iteration. Never throws; errors are counted and reported, and the next step retries
  /// (the transport reconnects with backoff).
  StepReport step();

  /// Runs step() on a worker thread every scan_interval until stop().
  void start();
  void stop();
  bool running() const { return worker_.joinable(); }

  StationCounters counters() const;
  const SensorStationConfig& config() const { return config_; }
  std::string describe() const { return transport_->describe(); }

 private:
  StepReport run_step();
  Result<void> take_references(const std::string& why);
  Result<Scan> scan_white_tile();
  /// Runs the drift check if it is due; true if the white tile has moved.
  Result<bool> white_drifted();
  /// Switches the lamp on at the start of a session; the time left to wait, or zero.
  Result<Duration> warm_up_left();
  StepReport error(std::string message);
  void log(const std::string& line);

  SensorStationConfig config_;
  std::unique_ptr<Transport> transport_;
  const Clock& clock_;
  NironeClient client_;
  std::shared_ptr<const AllergenModel> model_;
  WhiteTarget white_;
  ZoneSource zone_;
  AllergenDetector detector_;
  std::optional<References> refs_;
  uint64_t refs_session_ = 0;  // a new link session may be another sensor: re-reference
  bool refs_stale_ = false;
  std::string refs_serial_;  // the sensor the references (and the white check's baseline) are of
  TimePoint last_white_check_{};
  uint64_t warm_session_ = 0;
  TimePoint lamp_on_since_{};
  HitCallback on_hit_;
  LogCallback on_log_;

  mutable std::mutex counters_mutex_;
  StationCounters counters_;

  std::mutex wait_mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace roboclean::nir
