#pragma once
/** @file chi_square.h
 *  Chi-square quantiles for the residual tests (SPP's RAIM, the graph's fixed-DD test). */
#include <vector>

namespace gss::gnss {

/** Chi-square quantile: x with P(X <= x) = p for `dof` degrees of freedom. */
double chiSquareQuantile(double p, int dof);

/** The chi-square quantiles of one probability by degrees of freedom, computed on first use. */
class ChiSquareLimits {
 public:
  explicit ChiSquareLimits(double p) : p_(p) {}
  double probability() const { return p_; }
  /** x with P(X <= x) = p for `dof` degrees of freedom (0 for dof <= 0). */
  double at(int dof);

 private:
  double p_;
  std::vector<double> limits_;  // by degrees of freedom
};

}  // namespace gss::gnss
