#pragma once
/** @file marginals.h
 *  Marginal covariances from the Cholesky factor of H (= the inverse of H's blocks), never the
 *  dense inverse:
 *  - jointCovariance(vertices): the full covariance of a chosen set (for LAMBDA) by solving
 *    H X = E for the set's columns (cost: |set| forward/back substitutions).
 *  - blockDiagonal(vertices): the diagonal blocks of many vertices at once (position sigmas of a
 *    whole trajectory) by the Takahashi recursion on the pattern of L (selected inversion):
 *    Z = (L L^T)^-1, for j = n-1..0 and i in struct(j):
 *      Z_ij = -(1/L_jj) sum_{k in struct(j)} L_kj Z_ki,   Z_jj = 1/L_jj^2 - (1/L_jj) sum_k L_kj Z_kj,
 *    whose cost is of the order of one factorisation. */
#include <gss/graph/normal_equations.h>
#include <gss/graph/sparse_cholesky.h>

#include <Eigen/Core>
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
  const NormalEquations& equations_;
  const SparseCholesky& solver_;
};

}  // namespace gss::graph
