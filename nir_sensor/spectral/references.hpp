// Dark and white references, when to re-take them, reflectance, and the scan quality gates.
#pragma once

#include <chrono>
#include <limits>
#include <optional>
#include <string>

#include "base/result.hpp"
#include "base/time.hpp"
#include "nir_sensor/spectral/spectrum.hpp"

namespace roboclean::nir {

/// One raw scan with when and at what sensor temperature it was taken.
struct Scan {
  Spectrum raw;
  TimePoint taken_at{};
  double temperature_c = 0;
};

/// A dark (lamp off / black cap) and a white (PTFE tile) scan on the same grid.
struct References {
  Scan dark;
  Scan white;
};

/// Checks that dark and white share a grid and that white - dark > 0 everywhere.
Result<References> make_references(Scan dark, Scan white);

/// When references go stale: after max_age, or when the sensor temperature has moved more than
/// max_temperature_drift_c from the white reference's (the NIR reference's 30 min / 2 degC
/// defaults).
struct ReferencePolicy {
  Duration max_age = std::chrono::minutes(30);
  double max_temperature_drift_c = 2.0;
};

enum class RereferenceReason { Missing, Expired, TemperatureDrift, WhiteDrift };
const char* to_string(RereferenceReason r);

/// Why the references must be re-taken before scanning at @p now and @p temperature_c, or
/// nothing if they are still good. @p refs is null before the first references.
std::optional<RereferenceReason> rereference_reason(const ReferencePolicy& policy,
                                                    const References* refs, TimePoint now,
                                                    double temperature_c);

/// What a new white reference must look like to be trusted, and when the white tile is measured
/// again to catch drift that the temperature does not show (lamp ageing, a dirty window).
struct WhiteCheck {
  /// (W - D) must be at least this share of W on average: a white scanned with the lamp off or
  /// the window covered is barely brighter than dark.
  double min_contrast = 0.5;
  /// Against the previous accepted white: the mean of (W - D) / (W' - D') per point may move by
  /// this much (lamp ageing between references is slow) ...
  double max_level_change = 0.25;
  /// ... and that ratio's relative standard deviation (its shape) by this much: a white tile
  /// reflects all wavelengths alike, a powder in its place does not.
  double max_shape_change = 0.03;
  /// Drift check: a scan of the white tile under the current references must read R = 1 within
  /// this (largest deviation over the points), or the references are re-taken.
  double max_drift = 0.02;
  /// How often the drift check runs; zero: never.
  Duration drift_check_interval = std::chrono::minutes(5);
};

/// Checks a new dark/white pair; @p previous is the last accepted pair (null for the first).
/// The error says which test failed and by how much.
Result<void> check_white(const References& candidate, const References* previous,
                         const WhiteCheck& check);

/// Largest |R - 1| of a white-tile scan under @p refs.
Result<double> white_drift(const Spectrum& white_scan, const References& refs);

/// R = (S - D) / (W - D) per wavelength. Fails if the grids differ.
Result<Spectrum> reflectance(const Spectrum& sample, const References& refs);

struct QualityLimits {
  /// Raw detector level at or above which a point counts as saturated. The S2.0's full scale is
  /// not public, so this must come from configuration; the default disables the raw check.
  double saturation_level = std::numeric_limits<double>::infinity();
  /// Reflectance above this means stray light or saturation (white is 1).
  double max_reflectance = 1.5;
  /// Mean reflectance below this: nothing under the sensor, lamp off, or the window covered.
  double min_mean_reflectance = 0.02;
  double min_temperature_c = 0.0;
  double max_temperature_c = 50.0;
};

enum class QualityGate { Saturated, TooDark, Temperature };
const char* to_string(QualityGate g);

struct QualityFailure {
  QualityGate gate;
  std::string message;
};

/// Checks a raw scan (and its reflectance) against @p limits; the first failed gate wins.
std::expected<void, QualityFailure> check_quality(const Scan& scan, const Spectrum& reflectance,
                                                  const QualityLimits& limits);

}  // namespace roboclean::nir
