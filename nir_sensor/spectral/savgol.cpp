#include "nir_sensor/spectral/savgol.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace roboclean::nir {

Result<void> validate(const SavgolParams& p) {
  if (p.window < 1 || p.window % 2 == 0) {
    return fail(Errc::Invalid, fmt::format("savgol: window {} must be odd and positive", p.window));
  }
  if (p.polyorder < 0 || p.polyorder >= p.window) {
    return fail(Errc::Invalid, fmt::format("savgol: polyorder {} must be in 0..window-1 ({})",
                                           p.polyorder, p.window - 1));
  }
  // scipy returns all zeros here; that is never what a caller meant.
  if (p.deriv < 0 || p.deriv > p.polyorder) {
    return fail(Errc::Invalid,
                fmt::format("savgol: deriv {} must be in 0..polyorder ({})", p.deriv, p.polyorder));
  }
  if (!(p.delta > 0)) return fail(Errc::Invalid, "savgol: delta must be positive");
  return {};
}

Eigen::VectorXd savgol_dot_coeffs(const SavgolParams& p, int pos) {
  // Least squares for the polynomial, written as the minimum-norm solution of A c = e_deriv*d!/h^d
  // with A[j][k] = (k - pos)^j (as scipy does). Abscissae are scaled by s to keep A well
  // conditioned: A' = diag(s^-j) A, so the right-hand side scales by s^-deriv.
  const int w = p.window;
  const double s = std::max(1.0, static_cast<double>(w - 1) / 2.0);
  Eigen::MatrixXd a(p.polyorder + 1, w);
  for (int k = 0; k < w; ++k) {
    double x = static_cast<double>(k - pos) / s;
    double v = 1.0;
    for (int j = 0; j <= p.polyorder; ++j, v *= x)
      a(j, k) = v;
  }
  Eigen::VectorXd y = Eigen::VectorXd::Zero(p.polyorder + 1);
  double fact = 1.0;
  for (int i = 2; i <= p.deriv; ++i)
    fact *= i;
  y(p.deriv) = fact / std::pow(p.delta * s, p.deriv);
  return a.completeOrthogonalDecomposition().solve(y);
}

Result<SavgolFilter> SavgolFilter::make(const SavgolParams& p, Eigen::Index size) {
  if (auto ok = validate(p); !ok) return std::unexpected(ok.error());
  if (size < p.window) {
    return fail(
        Errc::Invalid,
        fmt::format("savgol: window {} is longer than the spectrum ({} points)", p.window, size));
  }
  SavgolFilter f;
  const int half = p.window / 2;
  f.size_ = size;
  f.centre_ = savgol_dot_coeffs(p, half);
  f.left_.resize(half, p.window);
  f.right_.resize(half, p.window);
  for (int i = 0; i < half; ++i) {
    f.left_.row(i) = savgol_dot_coeffs(p, i).transpose();
    f.right_.row(i) = savgol_dot_coeffs(p, half + 1 + i).transpose();
  }
  return f;
}

Eigen::VectorXd SavgolFilter::apply(const Eigen::VectorXd& x) const {
  const Eigen::Index w = centre_.size(), half = w / 2, n = size_;
  Eigen::VectorXd y(n);
  for (Eigen::Index i = half; i < n - half; ++i)
    y(i) = centre_.dot(x.segment(i - half, w));
  y.head(half) = left_ * x.head(w);
  y.tail(half) = right_ * x.tail(w);
  return y;
}

Result<Eigen::VectorXd> savgol_filter(const Eigen::VectorXd& x, const SavgolParams& p) {
  auto f = SavgolFilter::make(p, x.size());
  if (!f) return std::unexpected(f.error());
  return f->apply(x);
}

}  // namespace roboclean::nir
