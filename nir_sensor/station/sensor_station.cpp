#include "nir_sensor/station/sensor_station.hpp"

#include <fmt/format.h>

#include <cmath>
#include <exception>

#include "nir_sensor/spectral/preprocess.hpp"

namespace roboclean::nir {
namespace {

Scan to_scan(const RawScan& raw) {
  Scan s;
  s.raw.wavelengths_nm = raw.wavelengths_nm;
  s.raw.values.assign(raw.values.begin(), raw.values.end());
  s.taken_at = raw.time;
  // No temperature: the temperature gate rejects the scan rather than guessing.
  s.temperature_c = raw.temperature_c.value_or(std::nan(""));
  return s;
}

}  // namespace

SensorStation::SensorStation(SensorStationConfig config, std::unique_ptr<Transport> transport,
                             const Clock& clock, std::shared_ptr<const AllergenModel> model,
                             WhiteTarget white, ZoneSource zone)
    : config_(std::move(config)),
      transport_(std::move(transport)),
      clock_(clock),
      client_(*transport_, clock_, config_.link),
      model_(std::move(model)),
      white_(std::move(white)),
      zone_(std::move(zone)),
      detector_(config_.detector) {}

SensorStation::~SensorStation() {
  stop();
}

StationCounters SensorStation::counters() const {
  std::lock_guard lock(counters_mutex_);
  return counters_;
}

void SensorStation::log(const std::string& line) {
  if (on_log_) on_log_(config_.name + ": " + line);
}

StepReport SensorStation::error(std::string message) {
  {
    std::lock_guard lock(counters_mutex_);
    ++counters_.errors;
  }
  log(message);
  return {StepReport::Kind::Error, false, std::nullopt, std::nullopt, std::move(message)};
}

StepReport SensorStation::step() {
  {
    std::lock_guard lock(counters_mutex_);
    ++counters_.steps;
  }
  // The loop must survive anything, including an allocation failure deep in Eigen.
  try {
    return run_step();
  } catch (const std::exception& e) {
    return error(fmt::format("unexpected exception: {}", e.what()));
  }
}

Result<void> SensorStation::take_references(const std::string& why) {
  log(fmt::format("taking dark and white references ({})", why));
  auto dark = client_.scan(false);  // lamp off
  if (!dark) return fail(dark.error().code, "dark reference: " + dark.error().message);
  if (!white_) return fail(Errc::Unsupported, "no way to present the white reference tile");
  if (auto p = white_(true); !p) return fail(p.error().code, "white tile: " + p.error().message);
  auto white = client_.scan(true);
  (void)white_(false);  // withdraw whatever happened, or every later sample sees the tile
  if (!white) return fail(white.error().code, "white reference: " + white.error().message);
  Scan d = to_scan(*dark), w = to_scan(*white);
  if (std::isnan(w.temperature_c)) {
    return fail(Errc::Protocol, "white reference: the sensor gave no temperature");
  }
  auto refs = make_references(std::move(d), std::move(w));
  if (!refs) return std::unexpected(refs.error());
  refs_ = std::move(*refs);
  refs_session_ = transport_->session();
  refs_stale_ = false;
  std::lock_guard lock(counters_mutex_);
  ++counters_.references;
  return {};
}

StepReport SensorStation::run_step() {
  if (auto c = client_.connect(); !c) return error(describe() + ": " + c.error().message);

  bool referenced = false;
  std::optional<std::string> why;
  if (refs_ && refs_session_ != transport_->session()) why = "new link session";
  if (refs_stale_) why = to_string(RereferenceReason::TemperatureDrift);
  // The drift check needs a temperature, which only a scan brings: it is done on each sample
  // below, and a drifted sample marks the references stale for the next step.
  if (auto r = rereference_reason(config_.references, refs_ ? &*refs_ : nullptr, clock_.now(),
                                  refs_ ? refs_->white.temperature_c : 0.0)) {
    why = to_string(*r);
  }
  if (why) {
    if (auto r = take_references(*why); !r) return error(r.error().message);
    referenced = true;
  }

  auto raw = client_.scan(true);
  auto scanned = std::chrono::steady_clock::now();
  if (!raw) return error("scan: " + raw.error().message);
  Scan sample = to_scan(*raw);

  auto reject = [&](std::string reason) {
    {
      std::lock_guard lock(counters_mutex_);
      ++counters_.rejected;
    }
    log(reason);
    return StepReport{StepReport::Kind::Rejected, referenced, std::nullopt, std::nullopt,
                      std::move(reason)};
  };
  if (std::abs(sample.temperature_c - refs_->white.temperature_c) >
      config_.references.max_temperature_drift_c) {
    refs_stale_ = true;
    return reject(fmt::format("scan rejected: sensor at {:.1f} degC, references taken at {:.1f}",
                              sample.temperature_c, refs_->white.temperature_c));
  }
  auto r = reflectance(sample.raw, *refs_);
  if (!r) return error("reflectance: " + r.error().message);
  if (auto q = check_quality(sample, *r, config_.quality); !q) return reject(q.error().message);
  Spectrum absorbance = absorbance_from_reflectance(*r);
  auto classified = model_->classify(absorbance, InputKind::Absorbance);
  if (!classified) return error("classify: " + classified.error().message);

  ScanClassification scan;
  scan.sensor = config_.name;
  scan.robot = config_.robot;
  scan.zone = config_.fixed_zone ? config_.fixed_zone : zone_ ? zone_() : std::nullopt;
  scan.material = classified->unknown ? "unknown" : classified->label;
  scan.score = classified->score;
  scan.time = sample.taken_at;
  auto hit = detector_.add(scan);
  {
    std::lock_guard lock(counters_mutex_);
    ++counters_.scans;
    ++counters_.labels[scan.material];
    if (classified->unknown) ++counters_.unknown;
    if (config_.detector.allergens.contains(scan.material)) ++counters_.positives;
    if (hit) ++counters_.hits;
  }
  if (hit && on_hit_) {
    StationHit h{*hit, scanned, std::move(absorbance), *classified, std::nullopt};
    for (const ClassInfo& c : model_->classes())
      if (c.label == classified->label) h.limits = c;
    on_hit_(h);
  }
  return {StepReport::Kind::Classified, referenced, *classified, hit, {}};
}

void SensorStation::start() {
  if (worker_.joinable()) return;
  {
    std::lock_guard lock(wait_mutex_);
    stop_ = false;
  }
  worker_ = std::thread([this] {
    for (;;) {
      (void)step();
      std::unique_lock lock(wait_mutex_);
      if (wake_.wait_for(lock, config_.scan_interval, [this] { return stop_; })) return;
    }
  });
}

void SensorStation::stop() {
  {
    std::lock_guard lock(wait_mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

}  // namespace roboclean::nir
