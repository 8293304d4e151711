#pragma once
/** @file robust_kernel.h
 *  Robust kernels rho(s) of the squared whitened residual s = |r_w|^2; the edge's cost becomes
 *  1/2 rho(s). Applied by IRLS: the edge enters the normal equations with weight w = rho'(s),
 *  recomputed at every linearisation (the rho'' term is dropped, which keeps H positive).
 *    none   rho = s                                   w = 1
 *    Huber  rho = s (s <= k^2), 2 k sqrt(s) - k^2      w = min(1, k / sqrt(s))
 *    Cauchy rho = c^2 ln(1 + s / c^2)                  w = 1 / (1 + s / c^2)
 *    DCS    rho = s (s <= phi), phi (3 s - phi)/(s + phi)   w = min(1, 2 phi / (phi + s))^2
 *  (DCS: dynamic covariance scaling, Agarwal et al. 2013; its scale factor squared is w.) */

namespace gss::graph {

class RobustKernel {
 public:
  enum class Type { None, Huber, Cauchy, Dcs };

  RobustKernel() = default;
  static RobustKernel none() { return RobustKernel(); }
  /** `threshold` is k (Huber, in whitened units: sigmas), c (Cauchy) or phi (DCS, in s units). */
  static RobustKernel huber(double k) { return RobustKernel(Type::Huber, k); }
  static RobustKernel cauchy(double c) { return RobustKernel(Type::Cauchy, c); }
  static RobustKernel dcs(double phi) { return RobustKernel(Type::Dcs, phi); }

  Type type() const { return type_; }
  double threshold() const { return threshold_; }
  /** rho(s), s = squared whitened residual norm. */
  double rho(double s) const;
  /** rho'(s): the IRLS weight. */
  double weight(double s) const;
  /** Huber beyond k: rho is linear in |r|, so the cost has no curvature along r (the exact
   *  Hessian there is w J^T (I - r r^T / s) J; NormalEquations::setExactRobustCurvature). */
  bool linearInNorm(double s) const { return type_ == Type::Huber && s > threshold_ * threshold_; }

 private:
  RobustKernel(Type t, double threshold);
  Type type_ = Type::None;
  double threshold_ = 0.0;
};

}  // namespace gss::graph
