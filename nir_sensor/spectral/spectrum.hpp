// A spectrum on an arbitrary wavelength grid, and moving spectra between grids.
#pragma once

#include <string>
#include <vector>

#include "base/result.hpp"

namespace roboclean::nir {

/// One spectrum: values[i] was measured at wavelengths_nm[i]. The grid must be strictly
/// increasing; it need not be uniform.
struct Spectrum {
  std::vector<double> wavelengths_nm;
  std::vector<double> values;

  size_t size() const { return values.size(); }
};

/// Checks sizes, finiteness and a strictly increasing grid; @p what names the spectrum in errors.
Result<void> validate(const Spectrum& s, const std::string& what = "spectrum");

/// Linear interpolation of @p s onto @p grid. Fails (naming the gap) unless @p s covers the
/// whole grid: extrapolating a spectrum would invent data.
Result<Spectrum> resample(const Spectrum& s, const std::vector<double>& grid);

/// The points with lo <= wavelength <= hi.
Spectrum crop(const Spectrum& s, double lo_nm, double hi_nm);

/// The grid step when the grid is uniform to within @p tolerance of a step, else an error.
Result<double> uniform_step(const std::vector<double>& grid, double tolerance = 1e-3);

/// A uniform grid lo, lo+step, ... up to hi (inclusive, within rounding).
std::vector<double> uniform_grid(double lo_nm, double hi_nm, double step_nm);

}  // namespace roboclean::nir
