#pragma once
/** @file edge.h
 *  Edge (factor) base: connects vertices, computes its residual r(x) and analytic Jacobians
 *  dr/dx_v in one evaluateError(), and owns its noise model and robust kernel. The edge's cost is
 *  1/2 rho(|R r|^2). An edge holds only its measurement, noise and vertex links: the whitened
 *  residual and Jacobians of a linearisation live in a LinearizationWorkspace shared by all edges
 *  during assembly (one scratch per edge shape, sized once, so re-linearisation never touches the
 *  heap), and 24 h of 1 Hz RTK edges do not carry 24 h of dense Jacobians. */
#include <gss/graph/noise_model.h>
#include <gss/graph/robust_kernel.h>
#include <gss/graph/vertex.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace gss::graph {

struct Linearization;

class Edge {
 public:
  /** One residualDimension() x dimension(v) block per vertex, in vertex order. */
  using Jacobians = std::vector<Eigen::MatrixXd>;

  Edge(std::vector<Vertex*> vertices, int residualDimension, NoiseModel noise,
       RobustKernel kernel = RobustKernel::none());
  virtual ~Edge();
  Edge(const Edge&) = delete;
  Edge& operator=(const Edge&) = delete;

  /** Unwhitened residual at the current vertex values and, if `jacobians` is non-null, its
   *  Jacobians (pre-sized blocks: overwrite every entry). */
  virtual void evaluateError(Eigen::Ref<Eigen::VectorXd> residual, Jacobians* jacobians) const = 0;
  virtual const char* typeName() const = 0;

  const std::vector<Vertex*>& vertices() const { return vertices_; }
  int residualDimension() const { return residualDimension_; }
  const NoiseModel& noise() const { return noise_; }
  const RobustKernel& kernel() const { return kernel_; }
  void setKernel(const RobustKernel& k) { kernel_ = k; }

  /** Squared whitened residual norm s = |R r|^2 at the current values. */
  double squaredWhitenedNorm() const;
  /** 1/2 rho(s) at the current values. */
  double cost() const;

  /** Evaluates and whitens residual and Jacobians into `out` (sized for this edge's shape, e.g. by
   *  LinearizationWorkspace::forEdge), and sets the IRLS weight w = rho'(s). */
  void linearize(Linearization& out);
  /** The same into storage of the edge's own (allocated on first use; for tests and reports):
   *  whitenedResidual() and whitenedJacobian() then read it. */
  void linearize();
  const Eigen::VectorXd& whitenedResidual() const;
  const Eigen::MatrixXd& whitenedJacobian(int vertexIndex) const;
  /** Weight of the last linearisation (by either linearize()). */
  double irlsWeight() const { return weight_; }

 private:
  std::vector<Vertex*> vertices_;
  int residualDimension_;
  NoiseModel noise_;
  RobustKernel kernel_;
  double weight_ = 1.0;
  std::unique_ptr<Linearization> own_;  ///< only for the argument-less linearize()
};

/** Whitened residual R r, whitened Jacobians R J_v (one block per vertex) of one edge. */
struct Linearization {
  Eigen::VectorXd residual;
  Edge::Jacobians jacobians;
  /** Sizes the blocks for `e` (allocates only when the shape differs). */
  void shapeFor(const Edge& e);
};

/** Scratch linearisations shared by the edges of a graph during assembly: one per edge shape
 *  (residual dimension and vertex dimensions), created on first use and then reused, so that an
 *  assembly allocates nothing once every shape has been seen. */
class LinearizationWorkspace {
 public:
  /** A linearisation shaped for `e` (the same object for every edge of that shape; its values are
   *  those of the last edge linearised into it). */
  Linearization& forEdge(const Edge& e);
  std::size_t shapes() const { return entries_.size(); }

 private:
  struct Entry {
    std::vector<int> shape;  // residual dimension, then the vertex dimensions
    Linearization linearization;
  };
  static bool matches(const std::vector<int>& shape, const Edge& e);
  std::vector<std::unique_ptr<Entry>> entries_;  // stable addresses
  std::size_t last_ = 0;
};

}  // namespace gss::graph
