// PCA followed by linear discriminant analysis, with the distances used for rejecting
// materials the model was not trained on.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "base/result.hpp"

namespace roboclean::nir {

/// Principal axes of a set of spectra (rows), centred on their mean.
struct PcaBasis {
  Eigen::VectorXd mean;      ///< the mean-centring vector
  Eigen::MatrixXd loadings;  ///< p x r, orthonormal columns, by decreasing variance
};

PcaBasis fit_pca(const Eigen::MatrixXd& rows, int max_components);

/// LDA with equal priors on the first k PCA scores. Scores are whitened by the pooled
/// within-class covariance, so the squared distance to a class centroid is its Mahalanobis
/// distance and the LDA decision is the nearest centroid.
struct PcaLda {
  Eigen::VectorXd mean;       ///< p
  Eigen::MatrixXd loadings;   ///< p x k
  Eigen::MatrixXd whitening;  ///< k x k, lower triangular: L^-1 with S_pooled = L L^T
  Eigen::MatrixXd centroids;  ///< classes x k, in whitened coordinates

  struct Evaluation {
    int best = -1;
    Eigen::VectorXd d2;  ///< squared Mahalanobis distance to every class
    double q = 0;        ///< squared residual outside the PCA subspace (SIMCA's Q)
    double posterior = 0;
  };
  Evaluation evaluate(const Eigen::VectorXd& x) const;
  int components() const { return static_cast<int>(loadings.cols()); }
};

/// LDA on the first @p k axes of @p basis; @p labels are class indices 0..classes-1. Every class
/// needs a row; the pooled covariance needs more rows than classes. @p all_scores, if given, are
/// the rows' scores on (at least k of) the basis's axes, computed once for many k.
Result<PcaLda> fit_lda(const PcaBasis& basis, const Eigen::MatrixXd& rows,
                       const std::vector<int>& labels, int classes, int k,
                       const Eigen::MatrixXd* all_scores = nullptr);

/// The rows' scores on all of @p basis's axes.
Eigen::MatrixXd pca_scores(const PcaBasis& basis, const Eigen::MatrixXd& rows);

}  // namespace roboclean::nir
