#pragma once
/** @file lambda.h
 *  Integer least-squares ambiguity resolution by the LAMBDA method (Teunissen 1995): decorrelate the
 *  float ambiguities with an integer unimodular Z-transformation (LtDL reduction), then search the
 *  integer lattice in the decorrelated space for the best and second-best candidates (the
 *  shrinking-ellipsoid depth-first search of Chang, Yang & Zhou 2005, "MLAMBDA"). Written from the
 *  published algorithms. */
#include <vector>

#include <Eigen/Core>

namespace gss::rtk {

/** Result of an integer least-squares search. */
struct IntegerSolution {
  bool ok = false;                 ///< false: Q not positive definite or no candidate
  Eigen::VectorXd best;            ///< best integer vector (original ambiguity space)
  Eigen::VectorXd secondBest;      ///< second-best integer vector (when candidates >= 2)
  double bestSquaredNorm = 0;      ///< (a - best)^T Q^-1 (a - best)
  double secondSquaredNorm = 0;
  /** Ratio test statistic secondSquaredNorm / bestSquaredNorm (large = reliable). */
  double ratio() const { return bestSquaredNorm > 0 ? secondSquaredNorm / bestSquaredNorm : 1e9; }
  /** Bootstrapped success rate of the decorrelated problem, prod(2 Phi(1/(2 sqrt(d_i))) - 1). */
  double bootstrapSuccessRate = 0;
};

/** LtDL factorisation, reduction and search with reusable workspace (no allocation once sized). */
class LambdaSolver {
 public:
  /** Finds the `numCandidates` (>= 2 for a ratio) best integer vectors for float ambiguities
   *  `floatAmb` with covariance `Q` (symmetric positive definite). */
  IntegerSolution solve(const Eigen::VectorXd& floatAmb, const Eigen::MatrixXd& Q, int numCandidates = 2);

  /** Q = L^T diag(D) L with L unit lower triangular; false if Q is not positive definite. */
  static bool factorLtDL(const Eigen::MatrixXd& Q, Eigen::MatrixXd& L, Eigen::VectorXd& D);
  /** Decorrelates in place: afterwards Z^T Q Z = L^T diag(D) L with |L_ij| <= 1/2 and D ordered
   *  as the LAMBDA reduction leaves it. Z is integer and unimodular. */
  static void reduce(Eigen::MatrixXd& L, Eigen::VectorXd& D, Eigen::MatrixXd& Z);
  /** Integer search in the decorrelated space for `m` best candidates of zFloat (columns of zOut,
   *  squared norms ascending in sOut). Returns false if the search failed. */
  static bool search(const Eigen::MatrixXd& L, const Eigen::VectorXd& D, const Eigen::VectorXd& zFloat, int m,
                     Eigen::MatrixXd& zOut, Eigen::VectorXd& sOut);
  /** Bootstrapped success rate from the conditional variances D. */
  static double bootstrapSuccessRate(const Eigen::VectorXd& D);

 private:
  Eigen::MatrixXd L_, Z_, zCand_;
  Eigen::VectorXd D_, zFloat_, sCand_;
};

}  // namespace gss::rtk
