// The allergen classifier the daemon uses: load a model file once, classify spectra.
//
// Why PCA + LDA: the group that built the original RoboClean system (Nottingham; Rady et al.
// 2020, Sensors 20:230, >50 powdered foods on a small low-cost NIR sensor) found KNN and LDA
// the most accurate classifiers, and kept LDA in their later in-line work. LDA needs fewer
// dimensions than spectra per class, hence PCA first (components chosen by cross-validation).
// LDA over KNN because its pooled covariance gives a Mahalanobis distance to each class
// centroid: that distance, with SIMCA's Q residual outside the PCA subspace, is the "unknown
// material" test, combined DD-SIMCA style into one statistic with a per-class chi-square limit
// whose scales come from held-out spectra. KNN would need the whole training set at run time
// and has no calibrated distance.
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

/// The version of the model file this build writes. Version 1 files (per-class quantile limits
/// on distance and Q) are still read and classify as they always did.
inline constexpr int kModelVersion = 2;

struct Classification {
  std::string label;      ///< the nearest class, also when `unknown` is set
  double score = 0;       ///< LDA posterior probability of `label` (equal priors), 0..1
  double distance = 0;    ///< Mahalanobis distance to the label's centroid
  double q_residual = 0;  ///< squared distance from the model's PCA subspace
  double statistic = 0;   ///< the rejection statistic of `label` (see ClassInfo)
  double limit = 0;       ///< ... and its limit: unknown when statistic > limit
  bool unknown = false;   ///< beyond the label's limit
};

/// How a model refuses spectra of materials it was not trained on.
enum class Rejection {
  /// Version 1: distance and Q each against a quantile of held-out values.
  Quantile,
  /// Version 2, DD-SIMCA style: k d^2 / d0 + Nq Q / q0 against the chi-square(k + Nq) quantile
  /// at 1 - alpha; d0, q0 and Nq per class from held-out spectra (method of moments).
  Combined,
};

struct ClassInfo {
  std::string label;
  int training_rows = 0;
  double distance_limit = 0;  ///< Quantile: Mahalanobis distance at the validation quantile
  double q_limit = 0;         ///< Quantile: Q residual at the validation quantile
  double distance_scale = 0;  ///< Combined: d0, mean held-out squared distance to the class
  double q_scale = 0;         ///< Combined: q0, mean held-out Q
  double q_dof = 0;           ///< Combined: Nq, degrees of freedom of Q's scaled chi-square
  double limit = 0;           ///< Combined: chi-square(k + Nq) quantile at 1 - alpha
};

/// One point of the model-selection grid.
struct Candidate {
  PreprocessParams preprocess;
  int components = 0;
  double alpha = 0;
};

/// "SG(window 5, polyorder 2, deriv 2) + SNV, trim 2, 15 components, alpha 0.001".
std::string describe(const Candidate& c);

/// What cross-validation on the training set measured for one candidate.
struct CandidateScore {
  Candidate candidate;
  double nearest_correct = 0;   ///< held-out spectra whose nearest class is right
  double known_accepted = 0;    ///< held-out spectra accepted and right
  double open_set_refused = 0;  ///< leave-one-class-out: spectra of the left-out class refused
                                ///< (-1 with fewer than 3 classes)
  double criterion = 0;         ///< min(known_accepted, open_set_refused), or known_accepted
};

struct TrainOptions {
  InputKind input = InputKind::Absorbance;
  /// Preprocessing candidates; empty: default_preprocessing_grid(). One entry fixes it.
  std::vector<PreprocessParams> preprocessing;
  bool delta_from_grid = true;  ///< set savgol.delta to the grid step (derivatives per nm)
  int components = 0;           ///< 0: choose by cross-validation
  int max_components = 20;
  int folds = 5;
  /// False-refusal rate candidates for the limits; a single entry fixes it.
  std::vector<double> alphas{1e-2, 1e-3, 1e-4, 1e-5, 1e-6};
};

/// The preprocessing the search tries by default: Savitzky-Golay (polyorder 2) first or second
/// derivative over 5, 7 or 11 points, each with SNV and half a window trimmed at each end, and
/// SNV alone.
std::vector<PreprocessParams> default_preprocessing_grid();

struct TrainReport {
  int components = 0;
  std::vector<double> cv_accuracy;  ///< chosen preprocessing, by component count (index k - 1)
  double chosen_cv_accuracy = 0;
  std::string limits_from;  ///< "5-fold cross-validation" or "validation spectra"
  int folds = 0;
  double alpha = 0;
  CandidateScore chosen;               ///< the winner's training-set figures
  std::vector<CandidateScore> scores;  ///< every candidate tried (not stored in the model file)
};

class AllergenModel {
 public:
  /// Trains on labelled spectra: chooses preprocessing, components and alpha by cross-validation
  /// on @p training alone (see model_selection.hpp), then fits. The limits' scales come from
  /// @p validation if given, else from the held-out folds. Every row needs a label.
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
  Rejection rejection() const { return rejection_; }
  double alpha() const { return report_.alpha; }
  const TrainReport& training_report() const { return report_; }

 private:
  std::vector<double> grid_;
  std::optional<Preprocessor> pre_;
  PcaLda core_;
  std::vector<ClassInfo> classes_;
  Rejection rejection_ = Rejection::Combined;
  TrainReport report_;
};

}  // namespace roboclean::nir
