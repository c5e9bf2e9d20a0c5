// The allergen classifier the daemon uses: load a model file once, classify spectra.
//
// Why PCA + LDA: the group that built the original RoboClean system (Nottingham; Rady et al.
// 2020, Sensors 20:230, >50 powdered foods on a small low-cost NIR sensor) found KNN and LDA
// the most accurate classifiers, and kept LDA in their later in-line work. LDA needs fewer
// dimensions than spectra per class, hence PCA first (components chosen by cross-validation).
// LDA over KNN because its pooled covariance gives a Mahalanobis distance to each class
// centroid: that distance, with SIMCA's Q residual outside the PCA subspace, is the "unknown
// material" test, and both get per-class limits from held-out (validation) spectra. KNN would
// need the whole training set at run time and has no calibrated distance.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/result.hpp"
#include "nir_sensor/spectral/pca_lda.hpp"
#include "nir_sensor/spectral/preprocess.hpp"
#include "nir_sensor/spectral/spectra_csv.hpp"
#include "nir_sensor/spectral/spectrum.hpp"

namespace roboclean::nir {

/// The version of the model file this build reads and writes.
inline constexpr int kModelVersion = 1;

struct Classification {
  std::string label;      ///< the nearest class, also when `unknown` is set
  double score = 0;       ///< LDA posterior probability of `label` (equal priors), 0..1
  double distance = 0;    ///< Mahalanobis distance to the label's centroid
  double q_residual = 0;  ///< squared distance from the model's PCA subspace
  bool unknown = false;   ///< distance or Q beyond the label's validation limit
};

struct ClassInfo {
  std::string label;
  int training_rows = 0;
  double distance_limit = 0;  ///< Mahalanobis distance at the validation quantile
  double q_limit = 0;         ///< Q residual at the validation quantile
};

struct TrainOptions {
  InputKind input = InputKind::Absorbance;
  PreprocessParams preprocess;
  bool delta_from_grid = true;  ///< set savgol.delta to the grid step (derivatives per nm)
  int components = 0;           ///< 0: choose by cross-validation
  int max_components = 20;
  int folds = 5;
  double reject_quantile = 0.99;  ///< per-class limit = this quantile of held-out distances
};

struct TrainReport {
  int components = 0;
  std::vector<double> cv_accuracy;  ///< by component count, 1-based index - 1
  double chosen_cv_accuracy = 0;
  std::string limits_from;  ///< "5-fold cross-validation" or the validation file
};

class AllergenModel {
 public:
  /// Trains on labelled spectra; limits come from @p validation if given, else from the
  /// cross-validation folds. Every row of both tables needs a label.
  static Result<AllergenModel> train(const SpectraTable& training, const TrainOptions& options,
                                     const SpectraTable* validation = nullptr,
                                     TrainReport* report = nullptr);

  /// Parses a model file; errors name @p path and the offending field.
  static Result<AllergenModel> from_json(std::string_view text, const std::string& path);
  static Result<AllergenModel> load(const std::string& path);
  std::string to_json() const;
  Result<void> save(const std::string& path) const;

  /// Resamples @p s to the model's grid (refusing if it does not cover it), converts reflectance
  /// to absorbance if asked, preprocesses and classifies.
  Result<Classification> classify(const Spectrum& s, InputKind kind = InputKind::Absorbance) const;
  /// Classifies an absorbance vector already on wavelengths().
  Result<Classification> classify_on_grid(const Eigen::VectorXd& absorbance) const;

  const std::vector<double>& wavelengths() const { return grid_; }
  const std::vector<ClassInfo>& classes() const { return classes_; }
  const PreprocessParams& preprocess_params() const { return pre_->params(); }
  int components() const { return core_.components(); }

 private:
  std::vector<double> grid_;
  std::optional<Preprocessor> pre_;
  PcaLda core_;
  std::vector<ClassInfo> classes_;
  TrainReport report_;
};

}  // namespace roboclean::nir
