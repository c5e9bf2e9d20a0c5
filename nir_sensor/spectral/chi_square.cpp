#include "nir_sensor/spectral/chi_square.hpp"

#include <cmath>
#include <limits>

namespace roboclean::nir {

double regularized_gamma_p(double a, double x) {
  if (x <= 0) return 0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    // Series: converges fast below the mode.
    double term = 1 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return std::exp(log_prefix) * sum;
  }
  // Continued fraction for Q = 1 - P (modified Lentz).
  constexpr double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return 1 - std::exp(log_prefix) * h;
}

double chi_square_quantile(double p, double dof) {
  if (!(p > 0 && p < 1 && dof > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double a = dof / 2;
  double lo = 0, hi = std::max(1.0, dof);
  while (regularized_gamma_p(a, hi / 2) < p)
    hi *= 2;
  // Bisection: monotone and safe; 200 halvings reach double precision from any bracket.
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    double mid = (lo + hi) / 2;
    (regularized_gamma_p(a, mid / 2) < p ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

}  // namespace roboclean::nir
