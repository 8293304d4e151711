#include "gss/gnss/chi_square.h"

#include <algorithm>
#include <cmath>

#include <math.h>  // lgamma_r (glibc, POSIX)

namespace gss::gnss {

namespace {

/** Regularised lower incomplete gamma P(a, x): series for x < a + 1, else continued fraction. */
double regularisedGammaP(double a, double x) {
  if (x <= 0.0) return 0.0;
  int sign = 0;  // lgamma_r: std::lgamma writes the global signgam (a data race between graph threads)
  const double logPrefactor = a * std::log(x) - x - ::lgamma_r(a, &sign);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000 && std::fabs(term) > 1e-16 * std::fabs(sum); ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return sum * std::exp(logPrefactor);
  }
  // Lentz's evaluation of the continued fraction for Q(a, x).
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(logPrefactor) * h;
}

}  // namespace

double chiSquareQuantile(double p, int dof) {
  if (dof <= 0 || !(p > 0.0 && p < 1.0)) return 0.0;
  const double a = 0.5 * dof;
  double lo = 0.0, hi = std::max(10.0, 4.0 * dof);
  while (regularisedGammaP(a, 0.5 * hi) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-10 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (regularisedGammaP(a, 0.5 * mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double ChiSquareLimits::at(int dof) {
  if (dof <= 0) return 0.0;
  if (dof >= int(limits_.size())) {
    const std::size_t old = limits_.size();
    limits_.resize(std::size_t(dof) + 16);
    for (std::size_t k = old; k < limits_.size(); ++k) limits_[k] = chiSquareQuantile(p_, int(k));
  }
  return limits_[std::size_t(dof)];
}

}  // namespace gss::gnss
