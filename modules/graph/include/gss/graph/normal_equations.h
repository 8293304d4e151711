#pragma once
/** @file normal_equations.h
 *  Gauss-Newton normal equations H dx = -g of a graph, assembled block by block from the edges
 *  (g2o style): H = sum_e w_e J_e^T J_e, g = sum_e w_e J_e^T r_e with whitened J_e, r_e and IRLS
 *  weight w_e. Only one triangle of H is stored (compressed column): the upper one in the natural
 *  order, or, once the solver's analysis is known (permute), the triangle of P H P^T it factorises
 *  (CHOLMOD then copies nothing per factorisation). The sparsity pattern
 *  is built once; every edge receives the value-array offsets of its blocks, so re-assembly only
 *  refills values (never J^T J with a sparse product, measured 10-100x slower); the offsets of all
 *  edges live in one array here (not a heap block per edge: 24 h of 1 Hz holds ~0.9M edges). Edges are
 *  linearised one at a time into a shared LinearizationWorkspace and added at once, so no edge
 *  keeps Jacobians between assemblies. */
#include <gss/graph/graph.h>
#include <gss/graph/sparse_cholesky.h>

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
  /** Huber edges beyond their threshold enter H with their exact curvature, w J^T (I - r r^T / s) J
   *  (the rho'' term IRLS drops: the cost is linear in |r| there), instead of w J^T J; g is the
   *  same. Newton on the robust cost then converges quadratically where IRLS creeps (24 h of 1 Hz:
   *  8 iterations at a rate of ~0.6 from the Huber weights). H stays positive semi-definite per
   *  edge. Off by default. */
  void setExactRobustCurvature(bool on) { exactRobustCurvature_ = on; }
  bool exactRobustCurvature() const { return exactRobustCurvature_; }
  /** Edges of the last assembly that entered H with the exact curvature (0: H is the IRLS one). */
  std::size_t curvatureCorrectedEdges() const { return curvatureCorrectedEdges_; }
  /** Vertices free when the pattern was built and fixed (pinned) now. */
  int pinnedVertices() const;
  /** Upper triangle of H (diagonal last in every column) once assembled; after permute(), the
   *  triangle of P H P^T it asked for. */
  const SparseMatrix& hessian() const { return hessian_; }
  /** The pattern of H's upper triangle, there from construction (H's values only from the first
   *  assemble() or permute()): what a symbolic analysis reads. Not after permute(). */
  SparsePattern pattern() const;
  /** Lays H out as the `lower` (else upper) triangle of P H P^T, P the fill-reducing permutation
   *  (permutation[k] = unknown at factor position k), rows ascending in every column: what
   *  SparseCholesky::factorizePermuted takes as it is, instead of CHOLMOD copying H that way in
   *  every factorisation (24 h of 1 Hz: 97 MB at the memory peak). The edges' slots still address
   *  the natural layout, through a map to the permuted entries (4 bytes per entry of H: 32 MB at
   *  24 h). Values are kept (moved along); once per pattern. Called before the first assembly
   *  (as the Optimizer does), H's values never exist in the natural layout: the analysis runs
   *  without them (24 h: 65 MB less at its peak, the NESDIS ordering's copies of the pattern). */
  void permute(const std::vector<int>& permutation, bool lower);
  bool permuted() const { return !permutedPosition_.empty(); }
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
  void allocateNaturalHessian();
  void assignSlots();
  /** Where the natural layout's entry p lives in hessian_'s values (itself, or permuted). */
  struct NaturalLayout {
    double* values;
    double& operator[](int p) const { return values[p]; }
  };
  struct PermutedLayout {
    double* values;
    const int* position;
    double& operator[](int p) const { return values[position[p]]; }
  };
  const int* naturalOuter() const { return naturalOuter_.data(); }
  template <class Layout>
  double assembleInto(const Layout& h);
  template <class Layout>
  void addEdge(const Edge& e, const int* slots, Linearization& lin, bool exactCurvature, const Layout& h);
  /** J_v <- (I - r r^T / |r|^2) J_v for every block (after g has taken the unprojected J). */
  void projectOutResidual(Linearization& lin);

  Graph& graph_;
  LinearizationWorkspace workspace_;
  std::vector<Vertex*> freeVertices_;
  SparseMatrix hessian_;
  /** The natural upper layout (the slots' frame): column starts, and row indices until they move
   *  into hessian_ (first assembly) or are replaced by the permuted ones (permute). */
  std::vector<int> naturalOuter_, naturalInner_;
  std::vector<int> permutedPosition_;  ///< natural entry -> entry of hessian_ after permute()
  Eigen::VectorXd gradient_;
  /** Edge k's slots: nv (nv + 1) / 2 value offsets (pairIndex order, -1 for a fixed vertex) from
   *  slots_[slotStart_[k]]. */
  std::vector<int> slots_;
  std::vector<std::size_t> slotStart_;
  std::vector<int> transferScratch_;
  bool exactRobustCurvature_ = false;
  Eigen::RowVectorXd projection_;  ///< projectOutResidual's r^T J / |r|^2
  std::size_t curvatureCorrectedEdges_ = 0;
};

}  // namespace gss::graph
