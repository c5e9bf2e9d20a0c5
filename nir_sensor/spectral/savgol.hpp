// Savitzky-Golay smoothing and derivatives, with scipy.signal.savgol_filter's mode='interp'.
#pragma once

#include <Eigen/Dense>

#include "base/result.hpp"

namespace roboclean::nir {

struct SavgolParams {
  int window = 11;     ///< points; odd, > polyorder
  int polyorder = 2;   ///< degree of the local polynomial
  int deriv = 0;       ///< 0 = smoothing, 1 = first derivative, ...; <= polyorder
  double delta = 1.0;  ///< sample spacing (nm) so that derivatives are per nm

  bool operator==(const SavgolParams&) const = default;
};

Result<void> validate(const SavgolParams& p);

/// The weights that, dotted with x[0..window), give the fitted polynomial's deriv-th derivative
/// at index @p pos of the window (scipy's savgol_coeffs(..., pos=pos, use='dot')).
Eigen::VectorXd savgol_dot_coeffs(const SavgolParams& p, int pos);

/// scipy.signal.savgol_filter(x, window, polyorder, deriv, delta, mode='interp'): the centred
/// filter inside, and at each end the polynomial fitted to the first (last) whole window,
/// evaluated at the first (last) window/2 points. Needs x.size() >= window.
Result<Eigen::VectorXd> savgol_filter(const Eigen::VectorXd& x, const SavgolParams& p);

/// The same filter as a precomputed operator, for applying one parameter set to many spectra.
class SavgolFilter {
 public:
  static Result<SavgolFilter> make(const SavgolParams& p, Eigen::Index size);
  Eigen::VectorXd apply(const Eigen::VectorXd& x) const;
  Eigen::Index size() const { return size_; }

 private:
  Eigen::VectorXd centre_;  // weights at the window centre
  Eigen::MatrixXd left_;    // row i: weights for output i, over x[0..window)
  Eigen::MatrixXd right_;   // row i: weights for output size-half+i, over the last window
  Eigen::Index size_ = 0;
};

}  // namespace roboclean::nir
