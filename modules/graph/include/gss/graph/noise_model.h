#pragma once
/** @file noise_model.h
 *  Gaussian noise model of an edge as a square-root information matrix R (R^T R = Sigma^-1):
 *  the optimiser works with whitened residuals r_w = R r and Jacobians J_w = R J, so that the
 *  edge's cost is 1/2 |r_w|^2 = 1/2 r^T Sigma^-1 r. A full R is stored packed (its upper triangle
 *  row by row, m (m + 1) / 2 values), a diagonal one as its m inverse sigmas. */
#include <Eigen/Core>
#include <cstddef>
#include <memory>

namespace gss::graph {

class NoiseModel {
 public:
  enum class Kind { Isotropic, Diagonal, Full, DoubleDifference };

  /** Sigma = sigma^2 I. */
  static NoiseModel isotropic(int dimension, double sigma);
  /** Sigma = diag(sigmas^2). */
  static NoiseModel diagonal(const Eigen::VectorXd& sigmas);
  /** Full covariance (symmetric positive definite); R is the upper Cholesky factor of Sigma^-1.
   *  Throws std::invalid_argument if Sigma is not positive definite. */
  static NoiseModel fromCovariance(const Eigen::MatrixXd& covariance);
  /** Full square-root information (upper triangular). */
  static NoiseModel fromSqrtInformation(const Eigen::MatrixXd& upperR);
  /** The m DDs "ref - k" of independent single differences with sigmas `sdSigma_m` (index 0 = the
   *  reference): Sigma = D + s_0^2 1 1^T, D = diag(s_k^2) (doubleDifferenceCovariance), whitened in
   *  O(m) per column with the symmetric square root R = (I - beta v v^T) D^-1/2, v = s_0 D^-1/2 1,
   *  beta = 1 / (sqrt(1 + |v|^2) (1 + sqrt(1 + |v|^2))): R^T R = D^-1/2 (I - v v^T / (1 + |v|^2))
   *  D^-1/2 = Sigma^-1 (Sherman-Morrison). Stores m + 2 values instead of m (m + 1) / 2 and
   *  needs no O(m^3) factorisation. Throws std::invalid_argument unless all sigmas are > 0. */
  static NoiseModel doubleDifference(const Eigen::VectorXd& sdSigma_m);

  NoiseModel() = default;
  NoiseModel(const NoiseModel& other);
  NoiseModel& operator=(const NoiseModel& other);
  NoiseModel(NoiseModel&&) noexcept = default;
  NoiseModel& operator=(NoiseModel&&) noexcept = default;

  int dimension() const { return dimension_; }
  Kind kind() const { return kind_; }
  /** R as a dense matrix (for tests and reports; upper triangular except for DoubleDifference). */
  Eigen::MatrixXd sqrtInformation() const;
  Eigen::MatrixXd information() const;

  /** In place: rows of m <- R * m (m has dimension() rows). No allocation. */
  void whiten(Eigen::MatrixXd& m) const;
  void whiten(Eigen::VectorXd& v) const;
  void whiten(Eigen::Map<Eigen::VectorXd> v) const;

 private:
  /** R(i, k), k >= i, in the packed rows: row i starts at i m - i (i - 1) / 2. */
  double upper(int i, int k) const { return packed_[static_cast<size_t>(i * dimension_ - i * (i - 1) / 2 + (k - i))]; }
  /** Number of packed_ values for kind_ and dimension_. */
  std::size_t packedSize() const;
  /** Columns of a dimension() x cols column-major block with leading dimension ld. */
  void whitenBlock(double* data, int cols, int ld) const;

  Kind kind_ = Kind::Isotropic;
  int dimension_ = 0;
  double inverseSigma_ = 1.0;   // Isotropic: 1 / sigma; DoubleDifference: beta
  /** Diagonal: inverse sigmas; Full: upper triangle of R, packed by rows; DoubleDifference: the m
   *  values 1 / s_k, then s_0 (v_k = s_0 / s_k is formed where used, as it was formed when stored:
   *  m - 1 doubles less per group). An array, not a vector: every edge holds
   *  one noise model, and the size follows from kind_ and dimension_ (16 bytes less per edge). */
  std::unique_ptr<double[]> packed_;
};

}  // namespace gss::graph
