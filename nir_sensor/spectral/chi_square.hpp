// The chi-square distribution's quantile, for the unknown-material limits (no statistics
// library in the dependency set; this is the textbook regularised-gamma route).
#pragma once

namespace roboclean::nir {

/// P(a, x): the regularised lower incomplete gamma function, a > 0, x >= 0.
double regularized_gamma_p(double a, double x);

/// x with P(chi-square with @p dof degrees of freedom <= x) = @p p, for 0 < p < 1, dof > 0.
double chi_square_quantile(double p, double dof);

}  // namespace roboclean::nir
