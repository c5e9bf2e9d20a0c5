#include "nir_sensor/spectral/references.hpp"

#include <fmt/format.h>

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
