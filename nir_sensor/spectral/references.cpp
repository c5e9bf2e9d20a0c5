#include "nir_sensor/spectral/references.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace roboclean::nir {

namespace {

Result<void> same_grid(const Spectrum& a, const Spectrum& b, const char* what) {
  if (a.wavelengths_nm != b.wavelengths_nm) {
    return fail(Errc::Invalid, fmt::format("{}: the wavelength grids differ", what));
  }
  return {};
}

}  // namespace

Result<References> make_references(Scan dark, Scan white) {
  if (auto ok = validate(dark.raw, "dark reference"); !ok) return std::unexpected(ok.error());
  if (auto ok = validate(white.raw, "white reference"); !ok) return std::unexpected(ok.error());
  if (auto ok = same_grid(dark.raw, white.raw, "references"); !ok) {
    return std::unexpected(ok.error());
  }
  for (size_t i = 0; i < dark.raw.size(); ++i) {
    if (!(white.raw.values[i] > dark.raw.values[i])) {
      return fail(Errc::Invalid,
                  fmt::format("white reference is not brighter than dark at {} nm ({} <= {})",
                              dark.raw.wavelengths_nm[i], white.raw.values[i], dark.raw.values[i]));
    }
  }
  return References{std::move(dark), std::move(white)};
}

const char* to_string(RereferenceReason r) {
  switch (r) {
    case RereferenceReason::Missing:
      return "no references yet";
    case RereferenceReason::Expired:
      return "references expired";
    case RereferenceReason::TemperatureDrift:
      return "sensor temperature drifted";
    case RereferenceReason::WhiteDrift:
      return "white reference drifted";
  }
  return "?";
}

std::optional<RereferenceReason> rereference_reason(const ReferencePolicy& policy,
                                                    const References* refs, TimePoint now,
                                                    double temperature_c) {
  if (!refs) return RereferenceReason::Missing;
  TimePoint oldest = std::min(refs->dark.taken_at, refs->white.taken_at);
  if (now - oldest >= policy.max_age) return RereferenceReason::Expired;
  if (std::abs(temperature_c - refs->white.temperature_c) > policy.max_temperature_drift_c) {
    return RereferenceReason::TemperatureDrift;
  }
  return std::nullopt;
}

Result<void> check_white(const References& candidate, const References* previous,
                         const WhiteCheck& check) {
  const auto& w = candidate.white.raw.values;
  const auto& d = candidate.dark.raw.values;
  double signal = 0, white = 0;
  for (size_t i = 0; i < w.size(); ++i)
    signal += w[i] - d[i], white += std::abs(w[i]);
  if (!(white > 0) || signal / white < check.min_contrast) {
    return fail(Errc::Invalid,
                fmt::format("white reference refused: white - dark is {:.1f}% of white (at least "
                            "{:.0f}% expected; lamp off or window covered?)",
                            white > 0 ? 100 * signal / white : 0.0, 100 * check.min_contrast));
  }
  if (previous == nullptr ||
      previous->white.raw.wavelengths_nm != candidate.white.raw.wavelengths_nm)
    return {};
  std::vector<double> ratio(w.size());
  double mean = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    ratio[i] = (w[i] - d[i]) / (previous->white.raw.values[i] - previous->dark.raw.values[i]);
    mean += ratio[i] / static_cast<double>(w.size());
  }
  double var = 0;
  for (double r : ratio)
    var += (r / mean - 1) * (r / mean - 1) / static_cast<double>(ratio.size());
  const double shape = std::sqrt(var);
  if (std::abs(mean - 1) > check.max_level_change) {
    return fail(Errc::Invalid, fmt::format("white reference refused: {:.0f}% of the previous "
                                           "white's signal (allowed {:.0f}-{:.0f}%; is the tile "
                                           "under the sensor?)",
                                           100 * mean, 100 * (1 - check.max_level_change),
                                           100 * (1 + check.max_level_change)));
  }
  if (shape > check.max_shape_change) {
    return fail(Errc::Invalid,
                fmt::format("white reference refused: its spectrum differs in shape from the "
                            "previous white by {:.1f}% (allowed {:.1f}%; a dirty or wrong tile?)",
                            100 * shape, 100 * check.max_shape_change));
  }
  return {};
}

Result<double> white_drift(const Spectrum& white_scan, const References& refs) {
  auto r = reflectance(white_scan, refs);
  if (!r) return std::unexpected(r.error());
  double worst = 0;
  for (double v : r->values)
    worst = std::max(worst, std::abs(v - 1));
  return worst;
}

Result<Spectrum> reflectance(const Spectrum& sample, const References& refs) {
  if (auto ok = validate(sample, "sample"); !ok) return std::unexpected(ok.error());
  if (auto ok = same_grid(sample, refs.dark.raw, "sample and references"); !ok) {
    return std::unexpected(ok.error());
  }
  Spectrum r{sample.wavelengths_nm, std::vector<double>(sample.size())};
  for (size_t i = 0; i < sample.size(); ++i) {
    double d = refs.dark.raw.values[i];
    r.values[i] = (sample.values[i] - d) / (refs.white.raw.values[i] - d);
  }
  return r;
}

const char* to_string(QualityGate g) {
  switch (g) {
    case QualityGate::Saturated:
      return "saturated";
    case QualityGate::TooDark:
      return "too dark";
    case QualityGate::Temperature:
      return "temperature out of range";
  }
  return "?";
}

std::expected<void, QualityFailure> check_quality(const Scan& scan, const Spectrum& reflectance,
                                                  const QualityLimits& limits) {
  auto reject = [](QualityGate g, std::string why) {
    return std::unexpected(
        QualityFailure{g, fmt::format("scan rejected: {}: {}", to_string(g), why)});
  };
  if (!(scan.temperature_c >= limits.min_temperature_c &&
        scan.temperature_c <= limits.max_temperature_c)) {
    return reject(
        QualityGate::Temperature,
        fmt::format("sensor at {:.1f} degC, allowed {:.1f}..{:.1f} degC", scan.temperature_c,
                    limits.min_temperature_c, limits.max_temperature_c));
  }
  size_t count = 0, first = 0;
  for (size_t i = 0; i < scan.raw.size(); ++i) {
    bool raw_high = scan.raw.values[i] >= limits.saturation_level;
    bool r_high = i < reflectance.size() && reflectance.values[i] > limits.max_reflectance;
    if (raw_high || r_high) first = count++ == 0 ? i : first;
  }
  if (count > 0) {
    return reject(
        QualityGate::Saturated,
        fmt::format("{} of {} points, first at {} nm (raw {}, reflectance {:.3f})", count,
                    scan.raw.size(), scan.raw.wavelengths_nm[first], scan.raw.values[first],
                    first < reflectance.size() ? reflectance.values[first] : NAN));
  }
  double sum = 0;
  for (double v : reflectance.values)
    sum += v;
  double mean = reflectance.size() ? sum / static_cast<double>(reflectance.size()) : 0;
  if (!(mean >= limits.min_mean_reflectance)) {
    return reject(QualityGate::TooDark, fmt::format("mean reflectance {:.4f} below {:.4f}", mean,
                                                    limits.min_mean_reflectance));
  }
  return {};
}

}  // namespace roboclean::nir
