#include "nir_sensor/station/sensor_station.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>

#include "base/caught.hpp"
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

// The previous white is a baseline for the white check only for the same sensor.
std::string sensor_serial(const NironeClient& client) {
  return client.identity() ? client.identity()->serial : std::string();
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
    count_caught("nir_station");
    return error(fmt::format("unexpected exception: {}", e.what()));
  }
}

Result<Scan> SensorStation::scan_white_tile() {
  if (!white_) return fail(Errc::Unsupported, "no way to present the white reference tile");
  if (auto p = white_(true); !p) return fail(p.error().code, "white tile: " + p.error().message);
  auto white = client_.scan(true);
  (void)white_(false);  // withdraw whatever happened, or every later sample sees the tile
  if (!white) return fail(white.error().code, "white reference: " + white.error().message);
  Scan w = to_scan(*white);
  if (std::isnan(w.temperature_c)) {
    return fail(Errc::Protocol, "white reference: the sensor gave no temperature");
  }
  return w;
}

Result<void> SensorStation::take_references(const std::string& why) {
  log(fmt::format("taking dark and white references ({})", why));
  auto dark = client_.scan(false);  // lamp off
  if (!dark) return fail(dark.error().code, "dark reference: " + dark.error().message);
  auto w = scan_white_tile();
  if (!w) return std::unexpected(w.error());
  auto refs = make_references(to_scan(*dark), std::move(*w));
  if (!refs) return std::unexpected(refs.error());
  const std::string serial = sensor_serial(client_);
  const References* previous = refs_ && refs_serial_ == serial ? &*refs_ : nullptr;
  if (auto ok = check_white(*refs, previous, config_.white_check); !ok) {
    std::lock_guard lock(counters_mutex_);
    ++counters_.white_refused;
    return std::unexpected(ok.error());
  }
  refs_ = std::move(*refs);
  refs_session_ = transport_->session();
  refs_serial_ = serial;
  refs_stale_ = false;
  last_white_check_ = clock_.now();
  std::lock_guard lock(counters_mutex_);
  ++counters_.references;
  return {};
}

Result<bool> SensorStation::white_drifted() {
  const Duration every = config_.white_check.drift_check_interval;
  if (!refs_ || every <= Duration{0} || clock_.now() - last_white_check_ < every) return false;
  auto w = scan_white_tile();
  // The tile out of reach (a robot away from its base): scan samples meanwhile, check later.
  if (!w && (w.error().code == Errc::NotOnBase || w.error().code == Errc::Unsupported)) {
    return false;
  }
  if (!w) return fail(w.error().code, "drift check: " + w.error().message);
  auto drift = white_drift(w->raw, *refs_);
  if (!drift) return fail(drift.error().code, "drift check: " + drift.error().message);
  last_white_check_ = clock_.now();
  const bool moved = *drift > config_.white_check.max_drift;
  {
    std::lock_guard lock(counters_mutex_);
    ++counters_.drift_checks;
    counters_.drift_rereferences += moved;
  }
  if (moved) {
    log(
        fmt::format("white tile reads {:.1f}% off under the current references (allowed "
                    "{:.1f}%): new references needed",
                    100 * *drift, 100 * config_.white_check.max_drift));
  }
  return moved;
}

Result<Duration> SensorStation::warm_up_left() {
  if (warm_session_ != transport_->session()) {
    if (auto l = client_.set_lamp(config_.link.lamp_percent); !l) {
      return fail(l.error().code, "lamp: " + l.error().message);
    }
    warm_session_ = transport_->session();
    lamp_on_since_ = clock_.now();
    if (config_.warm_up > Duration{0}) {
      log(fmt::format("lamp on: warming up for {:.0f} s before the first scan",
                      std::chrono::duration<double>(config_.warm_up).count()));
    }
  }
  Duration left = std::max(Duration{0}, config_.warm_up - (clock_.now() - lamp_on_since_));
  std::lock_guard lock(counters_mutex_);
  counters_.warming_up = left > Duration{0};
  counters_.warm_up_remaining = left;
  return left;
}

StepReport SensorStation::run_step() {
  if (auto c = client_.connect(); !c) return error(describe() + ": " + c.error().message);
  auto left = warm_up_left();
  if (!left) return error(left.error().message);
  if (*left > Duration{0}) {
    return {StepReport::Kind::WarmingUp, false, std::nullopt, std::nullopt,
            fmt::format("lamp warming up: {:.0f} s left",
                        std::ceil(std::chrono::duration<double>(*left).count()))};
  }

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
  if (!why) {
    auto moved = white_drifted();
    if (!moved) return error(moved.error().message);
    if (*moved) why = to_string(RereferenceReason::WhiteDrift);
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
