#pragma once
/** @file gssm_partial_ar.h
 *  Partial ambiguity resolution in the decorrelated space (Teunissen's PAR) for the GSSM's batch
 *  arc ambiguities. After the LAMBDA reduction Q_z = Z^T Q Z = L^T diag(D) L, the trailing
 *  z_j..z_{n-1} are conditionally independent of the leading ones and have the marginal
 *  factorisation L[j:, j:], D[j:]; their bootstrapped success rate is prod_{i >= j} erf(1 / (2 sqrt(2 D_i))).
 *  The largest trailing subset whose success rate (with Q scaled by max(minVarianceScale, the
 *  subset's best squared norm / k)) reaches the bound and whose ratio test passes is fixed. Fixing
 *  z-combinations constrains the arcs linearly; the arcs are then read in the original space by
 *  conditioning on the fixed z_s = Z_s^T a (a_c = a - Q Z_s Q_zs^-1 (Z_s^T a - z_s),
 *  Q_c = Q - Q Z_s Q_zs^-1 Z_s^T Q): an arc whose conditional sigma is tiny is resolved, its integer
 *  is round(a_c). So a set of time-overlapping arcs too weak to fix whole (a new satellite,
 *  a short arc) still fixes its best-determined part. */
#include <vector>

#include <Eigen/Core>

namespace gss::graph {

struct PartialFixOptions {
  double ratioThreshold = 3.0;
  double minSuccessRate = 0.999;
  /** Q is taken as at least this optimistic: the success rate and the conditional sigmas use Q
   *  times max(minVarianceScale, best squared norm / k) (the ratio is scale-free). */
  double minVarianceScale = 1.0;
  /** Fewest z-combinations a validated subset may have. */
  int minCombinations = 4;
  /** An arc is resolved when its conditional sigma (scaled) is below this [cycles] ... */
  double maxConditionalSigma_cyc = 0.05;
  /** ... and its conditional estimate within this of an integer [cycles]. */
  double maxConditionalOffset_cyc = 0.25;
  /** A fixed combination with a variance in Q below this [cycles^2] is already held by a
   *  constraint (an earlier round): not reported again. */
  double constrainedVariance = 1e-6;
};

struct PartialFix {
  bool ok = false;
  int combinations = 0;          ///< z-combinations fixed
  double ratio = 0, successRate = 0;
  std::vector<int> resolved;     ///< indices (into the float vector) of the resolved arcs
  std::vector<double> integers;  ///< their integers, same order
  /** Fixed combinations that are the difference of two arcs neither of which is resolved:
   *  a_first - a_second = integer (indices into the float vector). */
  struct PairDifference {
    int first = 0, second = 0;
    double integer = 0;
  };
  std::vector<PairDifference> pairs;
  /** The other fixed combinations not yet constrained in Q (variance above
   *  PartialFixOptions::constrainedVariance) and not made of resolved arcs only:
   *  sum_i coefficients[i] a_{arcs[i]} = integer. */
  struct Combination {
    std::vector<int> arcs;
    std::vector<int> coefficients;
    double integer = 0;
  };
  std::vector<Combination> integerCombinations;
};

class PartialAmbiguityResolver {
 public:
  explicit PartialAmbiguityResolver(const PartialFixOptions& options) : options_(options) {}
  /** `a`: float ambiguities (cycles), `Q`: their covariance (SPD). */
  PartialFix resolve(const Eigen::VectorXd& a, const Eigen::MatrixXd& Q);

 private:
  PartialFixOptions options_;
  Eigen::MatrixXd L_, Z_, zCand_;
  Eigen::VectorXd D_, sCand_;
};

}  // namespace gss::graph
