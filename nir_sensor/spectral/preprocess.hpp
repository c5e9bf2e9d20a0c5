// The per-spectrum preprocessing chain: absorbance -> Savitzky-Golay -> SNV -> trim, and the
// mean-centring that the classifier applies with its training mean.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <string>

#include "base/result.hpp"
#include "nir_sensor/spectral/savgol.hpp"
#include "nir_sensor/spectral/spectrum.hpp"

namespace roboclean::nir {

enum class InputKind { Absorbance, Reflectance };

Result<InputKind> parse_input_kind(const std::string& word);
const char* to_string(InputKind kind);

/// Reflectance below this is treated as this: log10(1/R) must stay finite for dark pixels.
inline constexpr double kMinReflectance = 1e-4;

/// A = log10(1/R), with R clipped to [kMinReflectance, 2] first.
Eigen::VectorXd absorbance_from_reflectance(const Eigen::VectorXd& reflectance);
Spectrum absorbance_from_reflectance(const Spectrum& reflectance);

/// Standard normal variate: (x - mean(x)) / sd(x), sd with n-1 like R's sd(). Fails for a flat
/// spectrum, whose shape carries no information.
Result<Eigen::VectorXd> snv(const Eigen::VectorXd& x);

struct PreprocessParams {
  bool use_savgol = true;
  SavgolParams savgol{11, 2, 1, 2.0};  // the S2.0 defaults of the reference (window 22 nm)
  bool use_snv = true;
  int trim = 5;  ///< points dropped at each end after filtering (half the SG window)

  bool operator==(const PreprocessParams&) const = default;
};

/// Applies one PreprocessParams to spectra of one length.
class Preprocessor {
 public:
  static Result<Preprocessor> make(const PreprocessParams& p, Eigen::Index input_size);
  /// SG -> SNV -> trim on an absorbance vector of input_size() points.
  Result<Eigen::VectorXd> apply(const Eigen::VectorXd& absorbance) const;
  Eigen::Index input_size() const { return input_size_; }
  Eigen::Index output_size() const { return input_size_ - 2 * params_.trim; }
  const PreprocessParams& params() const { return params_; }

 private:
  PreprocessParams params_;
  Eigen::Index input_size_ = 0;
  std::optional<SavgolFilter> savgol_;
};

}  // namespace roboclean::nir
