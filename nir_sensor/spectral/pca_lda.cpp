#include "nir_sensor/spectral/pca_lda.hpp"

#include <fmt/format.h>

#include <cmath>

namespace roboclean::nir {

// Through the eigenvectors of the smaller Gram matrix rather than an SVD of the data: the
// model search fits a few hundred bases, and only the leading components (squared condition
// number notwithstanding) are ever used.
PcaBasis fit_pca(const Eigen::MatrixXd& rows, int max_components) {
  PcaBasis b;
  b.mean = rows.colwise().mean().transpose();
  Eigen::MatrixXd centred = rows.rowwise() - b.mean.transpose();
  const bool wide = centred.rows() < centred.cols();
  Eigen::MatrixXd gram = wide ? Eigen::MatrixXd(centred * centred.transpose())
                              : Eigen::MatrixXd(centred.transpose() * centred);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const Eigen::Index m = lambda.size();
  const double floor = 1e-12 * std::max(lambda(m - 1), 0.0);
  Eigen::Index r = 0;
  while (r < std::min<Eigen::Index>(max_components, m) && lambda(m - 1 - r) > floor)
    ++r;
  b.loadings.resize(centred.cols(), r);
  for (Eigen::Index j = 0; j < r; ++j) {
    Eigen::VectorXd v = eig.eigenvectors().col(m - 1 - j);
    if (wide) v = centred.transpose() * v;
    v.normalize();
    // A fixed sign (largest entry positive) keeps model files stable across platforms.
    Eigen::Index at = 0;
    v.cwiseAbs().maxCoeff(&at);
    if (v(at) < 0) v = -v;
    b.loadings.col(j) = v;
  }
  return b;
}

Result<PcaLda> fit_lda(const PcaBasis& basis, const Eigen::MatrixXd& rows,
                       const std::vector<int>& labels, int classes, int k,
                       const Eigen::MatrixXd* all_scores) {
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
  Eigen::MatrixXd scores =
      all_scores != nullptr
          ? Eigen::MatrixXd(all_scores->leftCols(k))
          : Eigen::MatrixXd((rows.rowwise() - basis.mean.transpose()) * m.loadings);  // n x k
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

Eigen::MatrixXd pca_scores(const PcaBasis& basis, const Eigen::MatrixXd& rows) {
  return (rows.rowwise() - basis.mean.transpose()) * basis.loadings;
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
