#pragma once
/** @file marginals.h
 *  Marginal covariances from the Cholesky factor of H (= the inverse of H's blocks), never the
 *  dense inverse:
 *  - jointCovariance(vertices): the full covariance of a chosen set (for LAMBDA). With
 *    H = P^T L L^T P, H^-1 = (L^-1 P)^T (L^-1 P), so Cov(S) = Y^T Y with Y = L^-1 P E_S: one sparse
 *    forward substitution per unknown, whose non-zeros lie on the path from its column to the root
 *    of the elimination tree (walked supernode by supernode), never a dense n x |S| solve
 *    (measured: 24 h of 1 Hz, 259k unknowns, 90 sets of 40 arcs: 56 s of dense solves).
 *  - blockDiagonal(vertices): the diagonal blocks of many vertices at once (position sigmas of a
 *    whole trajectory) by the Takahashi recursion on the pattern of L (selected inversion; on the
 *    solver's simplicial factor in place; a supernodal LL^T factor is converted to simplicial in
 *    place, which leaves the same factorisation in the solver; else on a simplicial copy), or for a few vertices
 *    (<= 2 % of the unknowns) by their forward paths as above:
 *    Z = (L L^T)^-1, for j = n-1..0 and i in struct(j):
 *      Z_ij = -(1/L_jj) sum_{k in struct(j)} L_kj Z_ki,   Z_jj = 1/L_jj^2 - (1/L_jj) sum_k L_kj Z_kj,
 *    whose cost is of the order of one factorisation. */
#include <gss/graph/normal_equations.h>
#include <gss/graph/sparse_cholesky.h>

#include <Eigen/Core>
#include <deque>
#include <vector>

namespace gss::graph {

class Marginals {
 public:
  /** `solver` must hold the factorisation of the undamped `equations.hessian()`. */
  Marginals(const NormalEquations& equations, const SparseCholesky& solver);

  /** Joint covariance of the free vertices in `vertices` (rows/columns in the given order). */
  Eigen::MatrixXd jointCovariance(const std::vector<const Vertex*>& vertices) const;
  /** Covariance of one free vertex. */
  Eigen::MatrixXd covariance(const Vertex& v) const { return jointCovariance({&v}); }
  /** Diagonal covariance blocks of each free vertex in `vertices` (selected inversion). */
  std::vector<Eigen::MatrixXd> blockDiagonal(const std::vector<const Vertex*>& vertices) const;

 private:
  /** Column -> node (supernode, or the column itself in a simplicial factor) of the factor, built on
   *  the first jointCovariance together with factorPosition_ (unknown -> factor column). */
  const std::vector<int>& nodeOfColumn() const;
  /** y_u = L^-1 e_{pos(u)} as the nodes of its elimination-tree path and their column values. */
  struct Path {
    std::vector<int> nodes, offsets;  // ascending node ids; offset of each one's values
    std::vector<double> values;
  };
  /** The forward substitutions L^-1 e_{pos(u)} of `unknowns` (y: scratch of n zeros, kept zero). */
  void forwardPaths(const std::vector<int>& unknowns, std::vector<Path>& paths, std::vector<double>& y) const;
  double pathDot(const Path& a, const Path& b) const;
  /** Cov(S) by dense solves H X = E (a factor without the LL^T node layout). */
  Eigen::MatrixXd jointCovarianceByDenseSolves(const std::vector<int>& unknowns) const;

  /** The forward paths of the unknowns jointCovariance was asked for, kept for later calls on the
   *  same factor (graph AR: an arc is in many overlapping windows and hypothesis pairs; 10 Hz for
   *  1 h: 2179 arcs, 1099 LAMBDA sets, the paths were a third of the run), up to kMaxCachedValues
   *  path values (64 MB). */
  static constexpr std::size_t kMaxCachedValues = std::size_t(8) << 20;
  const Path* cachedPath(int unknown) const;
  void forgetPaths() const;

  const NormalEquations& equations_;
  const SparseCholesky& solver_;
  mutable std::vector<int> nodeOfColumn_, factorPosition_;  ///< lazily, per factorisation
  mutable std::vector<int> pathIndex_;  ///< unknown -> index in paths_ (-1: not kept)
  mutable std::deque<Path> paths_;      ///< (a deque: references stay valid as it grows)
  mutable std::size_t pathValues_ = 0;
};

}  // namespace gss::graph
