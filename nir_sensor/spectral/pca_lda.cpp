#include "nir_sensor/spectral/pca_lda.hpp"

#include <fmt/format.h>

#include <cmath>

namespace roboclean::nir {

PcaBasis fit_pca(const Eigen::MatrixXd& rows, int max_components) {
  PcaBasis b;
  b.mean = rows.colwise().mean().transpose();
  Eigen::MatrixXd centred = rows.rowwise() - b.mean.transpose();
  Eigen::BDCSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  Eigen::Index r = std::min<Eigen::Index>(max_components, svd.rank());
  b.loadings = svd.matrixV().leftCols(r);
  return b;
}

Result<PcaLda> fit_lda(const PcaBasis& basis, const Eigen::MatrixXd& rows,
                       const std::vector<int>& labels, int classes, int k) {
  const Eigen::Index n = rows.rows();
  if (k < 1 || k > basis.loadings.cols()) {
    return fail(Errc::Invalid,
                fmt::format("{} components requested, {} available", k, basis.loadings.cols()));
  }
  if (n <= classes) {
    return fail(Errc::Invalid, fmt::format("{} spectra for {} classes: need more spectra than "
                                           "classes",
                                           n, classes));
  }
  PcaLda m;
  m.mean = basis.mean;
  m.loadings = basis.loadings.leftCols(k);
  Eigen::MatrixXd scores = (rows.rowwise() - basis.mean.transpose()) * m.loadings;  // n x k
  Eigen::MatrixXd means = Eigen::MatrixXd::Zero(classes, k);
  Eigen::VectorXd counts = Eigen::VectorXd::Zero(classes);
  for (Eigen::Index i = 0; i < n; ++i) {
    means.row(labels[i]) += scores.row(i);
    counts(labels[i]) += 1;
  }
  for (int c = 0; c < classes; ++c) {
    if (counts(c) == 0) return fail(Errc::Invalid, fmt::format("class {} has no spectra", c));
    means.row(c) /= counts(c);
  }
  Eigen::MatrixXd within = scores;
  for (Eigen::Index i = 0; i < n; ++i)
    within.row(i) -= means.row(labels[i]);
  Eigen::MatrixXd pooled = within.transpose() * within / static_cast<double>(n - classes);
  // A tiny ridge keeps the factorisation defined when a direction has no within-class spread.
  double ridge = 1e-10 * std::max(pooled.trace() / k, 1e-300);
  pooled.diagonal().array() += ridge;
  Eigen::LLT<Eigen::MatrixXd> llt(pooled);
  if (llt.info() != Eigen::Success) {
    return fail(Errc::Invalid, "pooled covariance is not positive definite");
  }
  Eigen::MatrixXd l = llt.matrixL();
  m.whitening = l.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(k, k));
  m.centroids = means * m.whitening.transpose();
  return m;
}

PcaLda::Evaluation PcaLda::evaluate(const Eigen::VectorXd& x) const {
  Evaluation e;
  Eigen::VectorXd c = x - mean;
  Eigen::VectorXd t = loadings.transpose() * c;
  e.q = (c - loadings * t).squaredNorm();
  Eigen::VectorXd u = whitening * t;
  e.d2 = (centroids.rowwise() - u.transpose()).rowwise().squaredNorm();
  Eigen::Index best = 0;
  double d2_best = e.d2.minCoeff(&best);
  e.best = static_cast<int>(best);
  e.posterior = 1.0 / (-(e.d2.array() - d2_best) / 2.0).exp().sum();
  return e;
}

}  // namespace roboclean::nir
