#pragma once
/** @file normal_equations.h
 *  Gauss-Newton normal equations H dx = -g of a graph, assembled block by block from the edges
 *  (g2o style): H = sum_e w_e J_e^T J_e, g = sum_e w_e J_e^T r_e with whitened J_e, r_e and IRLS
 *  weight w_e. Only the upper triangle of H is stored (compressed column). The sparsity pattern
 *  is built once; every edge receives the value-array offsets of its blocks, so re-assembly only
 *  refills values (never J^T J with a sparse product, measured 10-100x slower); the offsets of all
 *  edges live in one array here (not a heap block per edge: 24 h of 1 Hz holds ~0.9M edges). Edges are
 *  linearised one at a time into a shared LinearizationWorkspace and added at once, so no edge
 *  keeps Jacobians between assemblies. */
#include <gss/graph/graph.h>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace gss::graph {

class NormalEquations {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  /** Numbers the unknowns of `graph`, builds the pattern of H and the edges' block slots. */
  explicit NormalEquations(Graph& graph);

  int size() const { return static_cast<int>(gradient_.size()); }
  /** Linearises every edge at the current values, refills H and g; returns the cost there. A vertex
   *  setFixed(true) after construction is pinned: its unknowns stay (unit diagonal, zero gradient:
   *  zero step) and it acts as a constant on the others. */
  double assemble();
  /** Vertices free when the pattern was built and fixed (pinned) now. */
  int pinnedVertices() const;
  /** Upper triangle of H (diagonal last in every column). */
  const SparseMatrix& hessian() const { return hessian_; }
  const Eigen::VectorXd& gradient() const { return gradient_; }
  Graph& graph() { return graph_; }

  /** Gives `to`, about to replace edge `edgeIndex` of the graph in place, the Hessian slots of the
   *  edge there for its vertex pairs; false, changing nothing, if one of its free vertices is not
   *  among the old edge's (its blocks would lie outside the pattern). */
  bool transferSlots(std::size_t edgeIndex, const Edge& to);

  /** The free vertices' values as one state vector, and back (x <- x + dx for all of them). */
  void getState(Eigen::VectorXd& x) const;
  void setState(const Eigen::VectorXd& x);
  void applyStep(const Eigen::VectorXd& dx);

 private:
  void buildPattern();
  void assignSlots();
  void addEdge(const Edge& e, const int* slots, const Linearization& lin);

  Graph& graph_;
  LinearizationWorkspace workspace_;
  std::vector<Vertex*> freeVertices_;
  SparseMatrix hessian_;
  Eigen::VectorXd gradient_;
  /** Edge k's slots: nv (nv + 1) / 2 value offsets (pairIndex order, -1 for a fixed vertex) from
   *  slots_[slotStart_[k]]. */
  std::vector<int> slots_;
  std::vector<std::size_t> slotStart_;
  std::vector<int> transferScratch_;
};

}  // namespace gss::graph
