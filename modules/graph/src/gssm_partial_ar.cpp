#include "gss/graph/gssm_partial_ar.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "gss/rtk/lambda.h"

namespace gss::graph {

PartialFix PartialAmbiguityResolver::resolve(const Eigen::VectorXd& a, const Eigen::MatrixXd& Q) {
  PartialFix out;
  const int n = int(a.size());
  if (n < options_.minCombinations || !a.allFinite() || !Q.allFinite()) return out;
  if (!rtk::LambdaSolver::factorLtDL(Q, L_, D_)) return out;
  rtk::LambdaSolver::reduce(L_, D_, Z_);
  const Eigen::VectorXd z = Z_.transpose() * a;
  // Largest trailing subset by the unscaled success rate (scaling only lowers it).
  int j = n;
  double p = 1.0;
  while (j > 0) {
    const double pj = p * std::erf(1.0 / (2.0 * std::sqrt(2.0 * D_(j - 1) * options_.minVarianceScale)));
    if (pj < options_.minSuccessRate) break;
    p = pj;
    --j;
  }
  for (; n - j >= options_.minCombinations; ++j) {
    const int k = n - j;
    if (!rtk::LambdaSolver::search(L_.bottomRightCorner(k, k), D_.tail(k), z.tail(k), 2, zCand_, sCand_)) continue;
    const double best = std::max(sCand_(0), 1e-12);
    const double ratio = sCand_(1) / best;
    // A float farther from its integers than Q says is less certain than Q says.
    const double scale = std::max(options_.minVarianceScale, sCand_(0) / double(k));
    const double success = rtk::LambdaSolver::bootstrapSuccessRate(D_.tail(k) * scale);
    if (ratio < options_.ratioThreshold || success < options_.minSuccessRate) continue;
    // Condition the arcs on the fixed combinations z_s = Z_s^T a.
    const Eigen::MatrixXd Zs = Z_.rightCols(k);
    const Eigen::MatrixXd QZ = Q * Zs;
    const Eigen::LLT<Eigen::MatrixXd> Qzz((Zs.transpose() * QZ).eval());
    if (Qzz.info() != Eigen::Success) return out;
    const Eigen::VectorXd ac = a - QZ * Qzz.solve(z.tail(k) - zCand_.col(0));
    const Eigen::MatrixXd W = Qzz.matrixL().solve(QZ.transpose());  // Q_c = Q - W^T W
    out.ok = true;
    out.combinations = k;
    out.ratio = ratio;
    out.successRate = success;
    for (int i = 0; i < n; ++i) {
      const double var = std::max(0.0, Q(i, i) - W.col(i).squaredNorm()) * scale;
      const double r = std::round(ac(i));
      if (std::sqrt(var) < options_.maxConditionalSigma_cyc && std::fabs(ac(i) - r) < options_.maxConditionalOffset_cyc) {
        out.resolved.push_back(i);
        out.integers.push_back(r);
      }
    }
    // Fixed combinations z_c = +-(a_i - a_j) of two unresolved arcs: integer differences the GSSM
    // keeps as constraints (the arcs' integer clusters) although neither arc is determined alone.
    std::vector<char> isResolved(std::size_t(n), 0);
    for (int i : out.resolved) isResolved[std::size_t(i)] = 1;
    for (int c = 0; c < k; ++c) {
      if (Zs.col(c).dot(QZ.col(c)) < options_.constrainedVariance) continue;  // held already
      PartialFix::Combination combo;
      bool allResolved = true;
      for (int i = 0; i < n; ++i)
        if (Zs(i, c) != 0) {
          combo.arcs.push_back(i);
          combo.coefficients.push_back(int(std::lround(Zs(i, c))));
          allResolved = allResolved && isResolved[std::size_t(i)];
        }
      if (allResolved) continue;
      combo.integer = zCand_(c, 0);
      const bool pair = combo.arcs.size() == 2 && std::abs(combo.coefficients[0]) == 1 &&
                        combo.coefficients[0] == -combo.coefficients[1];
      if (pair && !isResolved[std::size_t(combo.arcs[0])] && !isResolved[std::size_t(combo.arcs[1])])
        out.pairs.push_back({combo.arcs[0], combo.arcs[1], double(combo.coefficients[0]) * combo.integer});  // z = s (a_i - a_j)
      else
        out.integerCombinations.push_back(std::move(combo));
    }
    return out;
  }
  return out;
}

}  // namespace gss::graph
