#pragma once
/** @file edge.h
 *  Edge (factor) base: connects vertices, computes its residual r(x) and analytic Jacobians
 *  dr/dx_v in one evaluateError(), and owns its noise model and robust kernel. The edge's cost is
 *  1/2 rho(|R r|^2). All workspace (residual, Jacobians, Hessian slots) is allocated once when the
 *  edge is built, so re-linearisation never touches the heap. */
#include <gss/graph/noise_model.h>
#include <gss/graph/robust_kernel.h>
#include <gss/graph/vertex.h>

#include <Eigen/Core>
#include <vector>

namespace gss::graph {

class Edge {
 public:
  /** One residualDimension() x dimension(v) block per vertex, in vertex order. */
  using Jacobians = std::vector<Eigen::MatrixXd>;

  Edge(std::vector<Vertex*> vertices, int residualDimension, NoiseModel noise,
       RobustKernel kernel = RobustKernel::none());
  virtual ~Edge() = default;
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

  /** Evaluates and whitens residual and Jacobians, and the IRLS weight w = rho'(s). */
  void linearize();
  const Eigen::VectorXd& whitenedResidual() const { return residual_; }
  const Eigen::MatrixXd& whitenedJacobian(int vertexIndex) const { return jacobians_[vertexIndex]; }
  double irlsWeight() const { return weight_; }

 private:
  friend class NormalEquations;
  std::vector<Vertex*> vertices_;
  int residualDimension_;
  NoiseModel noise_;
  RobustKernel kernel_;
  mutable Eigen::VectorXd residual_;
  Jacobians jacobians_;
  double weight_ = 1.0;
  /** Value-array offsets of this edge's Hessian blocks, filled by NormalEquations (see there). */
  std::vector<int> hessianSlots_;
};

}  // namespace gss::graph
