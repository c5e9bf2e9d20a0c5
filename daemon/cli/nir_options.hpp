// Options `nir train` and `nir evaluate` share.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "daemon/cli/args.hpp"
#include "nir_sensor/spectral/allergen_model.hpp"
#include "nir_sensor/spectral/spectra_csv.hpp"

namespace roboclean::cli {

/// --input absorbance|reflectance (default absorbance).
nir::InputKind nir_input_option(Args& args);

/// --input, --window/--polyorder/--deriv/--trim/--no-savgol/--no-snv (any of them fixes the
/// preprocessing instead of searching), --components, --max-components, --folds, --alpha.
void nir_training_options(Args& args, nir::TrainOptions& opt);

/// --range LO HI and --grid LO HI STEP, applied to every table read.
struct NirTableShape {
  std::optional<std::pair<double, double>> range;
  std::vector<double> grid;

  static NirTableShape parse(Args& args);
  Result<nir::SpectraTable> read(const std::string& path) const;
};

/// Prints "roboclean nir: <message>" and returns the failure exit code.
int nir_report(const Error& e);

}  // namespace roboclean::cli
