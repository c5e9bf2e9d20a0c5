// Model choice by cross-validation on the training set alone (used by AllergenModel::train).
//
// The procedure, for every candidate preprocessing p (default_preprocessing_grid()), component
// count k (classes - 1 .. max) and false-refusal rate alpha (1e-2 .. 1e-6):
//  1. K-fold cross-validation (folds are contiguous blocks within each class, so replicate scans
//     of one sample stay together): every training spectrum is classified by a PCA-LDA fitted
//     without its fold; its squared Mahalanobis distance d^2 to its own class and its Q residual
//     are kept.
//  2. Per class, the limit's scales come from those held-out values (method of moments, as in
//     DD-SIMCA): d0 = mean d^2, q0 = mean Q, Nq = round(2 q0^2 / var Q). A spectrum nearest to
//     class c is accepted when k d^2/d0 + Nq Q/q0 <= chi-square(k + Nq) quantile at 1 - alpha.
//  3. known_accepted: the share of held-out spectra that are nearest to their own class and
//     accepted, each fold judged with scales estimated from the other folds only.
//  4. open_set_refused: each class in turn is left out entirely; steps 1-2 run on the others,
//     and the left-out class's spectra are classified: the share refused as unknown.
//  5. The criterion is min(known_accepted, open_set_refused) (known_accepted alone with fewer
//     than 3 classes); the highest wins, ties going to the first preprocessing in list order,
//     then the fewest components; of that pair's alphas tying with the best, the middle one.
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "base/result.hpp"
#include "nir_sensor/spectral/allergen_model.hpp"

namespace roboclean::nir::selection {

/// The classes of the training rows, numbered in sorted label order so that the model does not
/// depend on row order.
struct ClassIndex {
  std::map<std::string, int> of_label;
  std::vector<std::string> labels;                 ///< by class number
  std::vector<int> y;                              ///< class of each row
  std::vector<std::vector<Eigen::Index>> members;  ///< rows of each class

  int count() const { return static_cast<int>(labels.size()); }
};

/// Fails with fewer than 2 classes or a class with fewer than 2 rows.
Result<ClassIndex> index_classes(const std::vector<std::string>& labels);

/// Fold of each row: contiguous blocks within each class.
std::vector<int> assign_folds(const ClassIndex& ci, int folds);

/// The scaled-chi-square parameters of one class's held-out d^2 and Q.
struct ClassScale {
  double d0 = 0;
  double q0 = 0;
  double nq = 1;
};
ClassScale fit_scale(const std::vector<double>& d2, const std::vector<double>& q);
/// k d^2 / d0 + Nq Q / q0.
double statistic(int k, double d2, double q, const ClassScale& s);
/// The chi-square(k + Nq) quantile at 1 - alpha.
double limit(int k, const ClassScale& s, double alpha);

struct SearchResult {
  size_t preprocessing = 0;  ///< index into the candidate list
  CandidateScore best;
  std::vector<CandidateScore> scores;
  std::vector<double> cv_accuracy;  ///< nearest-class CV accuracy of the winner's preprocessing
};

/// Runs the procedure on @p rows (one preprocessed matrix per candidate of @p preprocessing).
Result<SearchResult> search(const std::vector<Eigen::MatrixXd>& rows,
                            const std::vector<PreprocessParams>& preprocessing,
                            const ClassIndex& ci, const TrainOptions& options);

/// Held-out d^2 to the own class and Q of every row, for the @p k components given.
struct HeldOutRows {
  std::vector<double> d2;
  std::vector<double> q;
};
Result<HeldOutRows> held_out_rows(const Eigen::MatrixXd& x, const ClassIndex& ci, int folds, int k);

}  // namespace roboclean::nir::selection
