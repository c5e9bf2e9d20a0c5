#include "nir_sensor/spectral/spectrum.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace roboclean::nir {

Result<void> validate(const Spectrum& s, const std::string& what) {
  if (s.wavelengths_nm.size() != s.values.size()) {
    return fail(Errc::Invalid, fmt::format("{}: {} wavelengths but {} values", what,
                                           s.wavelengths_nm.size(), s.values.size()));
  }
  if (s.values.size() < 2) return fail(Errc::Invalid, what + ": fewer than 2 points");
  for (size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s.wavelengths_nm[i]) || !std::isfinite(s.values[i])) {
      return fail(Errc::Invalid, fmt::format("{}: point {} ({} nm) is not a finite number", what, i,
                                             s.wavelengths_nm[i]));
    }
    if (i > 0 && !(s.wavelengths_nm[i] > s.wavelengths_nm[i - 1])) {
      return fail(Errc::Invalid,
                  fmt::format("{}: wavelengths must increase strictly ({} nm after {} nm)", what,
                              s.wavelengths_nm[i], s.wavelengths_nm[i - 1]));
    }
  }
  return {};
}

Result<Spectrum> resample(const Spectrum& s, const std::vector<double>& grid) {
  if (auto ok = validate(s); !ok) return std::unexpected(ok.error());
  const auto& w = s.wavelengths_nm;
  if (grid.empty()) return fail(Errc::Invalid, "resample: empty target grid");
  // Half a femtometre of slack so that grids written with rounding still count as covered.
  constexpr double kSlack = 1e-6;
  if (grid.front() < w.front() - kSlack || grid.back() > w.back() + kSlack) {
    return fail(Errc::Invalid, fmt::format("spectrum covers {}-{} nm but the model needs {}-{} nm",
                                           w.front(), w.back(), grid.front(), grid.back()));
  }
  Spectrum out{grid, std::vector<double>(grid.size())};
  size_t j = 0;
  for (size_t i = 0; i < grid.size(); ++i) {
    double x = std::clamp(grid[i], w.front(), w.back());
    while (j + 2 < w.size() && w[j + 1] < x)
      ++j;
    double t = (x - w[j]) / (w[j + 1] - w[j]);
    out.values[i] = s.values[j] + t * (s.values[j + 1] - s.values[j]);
  }
  return out;
}

Spectrum crop(const Spectrum& s, double lo_nm, double hi_nm) {
  Spectrum out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s.wavelengths_nm[i] >= lo_nm && s.wavelengths_nm[i] <= hi_nm) {
      out.wavelengths_nm.push_back(s.wavelengths_nm[i]);
      out.values.push_back(s.values[i]);
    }
  }
  return out;
}

Result<double> uniform_step(const std::vector<double>& grid, double tolerance) {
  if (grid.size() < 2) return fail(Errc::Invalid, "wavelength grid has fewer than 2 points");
  double step = (grid.back() - grid.front()) / static_cast<double>(grid.size() - 1);
  for (size_t i = 1; i < grid.size(); ++i) {
    double d = grid[i] - grid[i - 1];
    if (std::abs(d - step) > tolerance * step) {
      return fail(
          Errc::Invalid,
          fmt::format("wavelength grid is not uniform: step {} nm at {} nm, mean step {} nm", d,
                      grid[i], step));
    }
  }
  return step;
}

std::vector<double> uniform_grid(double lo_nm, double hi_nm, double step_nm) {
  std::vector<double> g;
  if (!(step_nm > 0) || hi_nm < lo_nm) return g;
  auto n = static_cast<size_t>(std::floor((hi_nm - lo_nm) / step_nm + 1e-9)) + 1;
  for (size_t i = 0; i < n; ++i)
    g.push_back(lo_nm + step_nm * static_cast<double>(i));
  return g;
}

}  // namespace roboclean::nir
