#pragma once
/** @file marginal_prior_edge.h
 *  Dense Gaussian prior on an ordered set of vertices, the result of marginalising other vertices
 *  out of a graph (the Schur complement), and the marginalisation itself.
 *
 *  A prior is kept as information H and information vector b at a linearisation point x0: its
 *  cost is 1/2 dx^T H dx - b^T dx (+ const), dx = x - x0, minimal at H dx = b. As an edge it is the
 *  residual r = R dx - d with R^T R = H and R^T d = b, so 1/2 |r|^2 = that cost + 1/2 |d|^2. H may
 *  be singular (a gauge direction, a vertex seen only through differences): R = Lambda^1/2 V^T over
 *  the eigenvalues of H above 1e-12 of the largest, d = Lambda^-1/2 V^T b; the residual has one row
 *  per kept eigenvalue. */
#include <gss/graph/edge.h>

#include <Eigen/Core>
#include <vector>

namespace gss::graph {

/** A dense Gaussian on `vertices` (in this order; dimension = sum of their dimensions). */
struct DensePrior {
  std::vector<Vertex*> vertices;
  Eigen::MatrixXd information;        ///< H
  Eigen::VectorXd informationVector;  ///< b
  Eigen::VectorXd linearizationPoint; ///< x0, the vertices' values when it was formed
  int dimension() const { return int(linearizationPoint.size()); }
};

class MarginalPriorEdge : public Edge {
 public:
  /** Throws std::invalid_argument when the sizes disagree, a value is not finite, or H has no
   *  positive eigenvalue (nothing to constrain). */
  MarginalPriorEdge(std::vector<Vertex*> vertices, const Eigen::MatrixXd& information,
                    const Eigen::VectorXd& informationVector, const Eigen::VectorXd& linearizationPoint);
  explicit MarginalPriorEdge(const DensePrior& prior)
      : MarginalPriorEdge(prior.vertices, prior.information, prior.informationVector, prior.linearizationPoint) {}

  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "MarginalPrior"; }

  /** The square-root factor of (H, b): R (rank x n) and d (rank). */
  struct SquareRoot {
    Eigen::MatrixXd R;
    Eigen::VectorXd d;
  };
  static SquareRoot squareRoot(const Eigen::MatrixXd& information, const Eigen::VectorXd& informationVector);

 private:
  MarginalPriorEdge(std::vector<Vertex*> vertices, SquareRoot factor, const Eigen::VectorXd& linearizationPoint);
  Eigen::MatrixXd R_;
  Eigen::VectorXd d_, x0_;
};

/** Linearises `edges` at the current values of their vertices (whitened, with the IRLS weight of
 *  their kernel), forms their normal equations H dx = -g over the free vertices they touch, and
 *  eliminates `eliminated` by the Schur complement:
 *    H' = H_kk - H_km H_mm^-1 H_mk,   g' = g_k - H_km H_mm^-1 g_m,   b = -g'.
 *  The result is the prior on the kept free vertices (in order of first appearance in `edges`) at
 *  their current values. Fixed vertices are constants (their residual enters, no column). A singular
 *  H_mm is inverted on its range (a direction without information passes none on). Throws
 *  std::invalid_argument if an eliminated vertex is fixed or touched by no edge. */
DensePrior marginalizeVertices(const std::vector<Edge*>& edges, const std::vector<const Vertex*>& eliminated);

/** Removes from a prior (H, b) the information on the common shift of the unknowns `shifted`
 *  (indices into its unknowns): with u their indicator, the shift s of x = x' + u s is marginalised,
 *  H' = H - H u (u^T H u)^-1 u^T H, b' = b - H u (u^T H u)^-1 u^T b, so H' u = 0. This is the gauge
 *  hand-over of single-difference ambiguities: a prior formed with a held pivot is the information
 *  on the arcs relative to the pivot; once the pivot is gone, only their differences are
 *  information. Returns false (prior unchanged) when u^T H u is zero (the prior does not see it). */
bool removeCommonShift(Eigen::MatrixXd& information, Eigen::VectorXd& informationVector, const std::vector<int>& shifted);

}  // namespace gss::graph
