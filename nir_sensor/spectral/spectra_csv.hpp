// Labelled spectra as CSV: header `label,<nm>,<nm>,...`, then one spectrum per row.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.hpp"
#include "nir_sensor/spectral/spectrum.hpp"

namespace roboclean::nir {

struct SpectraTable {
  std::vector<double> wavelengths_nm;
  std::vector<std::string> labels;  ///< "" where a row has no label
  Eigen::MatrixXd values;           ///< one row per spectrum
  std::vector<int> lines;           ///< the CSV line of each row, for messages

  Eigen::Index rows() const { return values.rows(); }
  Spectrum spectrum(Eigen::Index row) const;
  bool all_labelled() const;
};

/// Parses CSV text; errors read `path:line:column: reason`. Fields may be double-quoted (as R's
/// write.csv does); header wavelengths may carry an " nm" suffix and must increase strictly.
Result<SpectraTable> parse_spectra_csv(std::string_view text, const std::string& path);
Result<SpectraTable> read_spectra_csv(const std::string& path);

/// The columns with lo <= wavelength <= hi; fails if fewer than 2 remain.
Result<SpectraTable> crop(const SpectraTable& table, double lo_nm, double hi_nm);
/// Every row linearly interpolated onto @p grid (which the table must cover).
Result<SpectraTable> resample(const SpectraTable& table, const std::vector<double>& grid);

/// Writes the same format (full double precision).
std::string format_spectra_csv(const SpectraTable& table);

}  // namespace roboclean::nir
