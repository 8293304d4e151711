#pragma once
/** @file noise_model.h
 *  Gaussian noise model of an edge as a square-root information matrix R (R^T R = Sigma^-1):
 *  the optimiser works with whitened residuals r_w = R r and Jacobians J_w = R J, so that the
 *  edge's cost is 1/2 |r_w|^2 = 1/2 r^T Sigma^-1 r. */
#include <Eigen/Core>

namespace gss::graph {

class NoiseModel {
 public:
  enum class Kind { Isotropic, Diagonal, Full };

  /** Sigma = sigma^2 I. */
  static NoiseModel isotropic(int dimension, double sigma);
  /** Sigma = diag(sigmas^2). */
  static NoiseModel diagonal(const Eigen::VectorXd& sigmas);
  /** Full covariance (symmetric positive definite); R is the upper Cholesky factor of Sigma^-1.
   *  Throws std::invalid_argument if Sigma is not positive definite. */
  static NoiseModel fromCovariance(const Eigen::MatrixXd& covariance);
  /** Full square-root information (upper triangular). */
  static NoiseModel fromSqrtInformation(const Eigen::MatrixXd& upperR);

  int dimension() const { return dimension_; }
  Kind kind() const { return kind_; }
  /** R as a dense matrix (for tests and reports). */
  Eigen::MatrixXd sqrtInformation() const;
  Eigen::MatrixXd information() const;

  /** In place: rows of m <- R * m (m has dimension() rows). No allocation. */
  void whiten(Eigen::MatrixXd& m) const;
  void whiten(Eigen::VectorXd& v) const;

 private:
  Kind kind_ = Kind::Isotropic;
  int dimension_ = 0;
  double inverseSigma_ = 1.0;      // Isotropic
  Eigen::VectorXd inverseSigmas_;  // Diagonal
  Eigen::MatrixXd upperR_;         // Full (upper triangular)
};

}  // namespace gss::graph
