#include <gss/graph/edge.h>

#include <stdexcept>

namespace gss::graph {

Edge::Edge(std::vector<Vertex*> vertices, int residualDimension, NoiseModel noise, RobustKernel kernel)
    : vertices_(std::move(vertices)),
      residualDimension_(residualDimension),
      noise_(std::move(noise)),
      kernel_(kernel),
      residual_(Eigen::VectorXd::Zero(residualDimension)) {
  if (noise_.dimension() != residualDimension)
    throw std::invalid_argument("Edge: noise model dimension differs from the residual's");
  jacobians_.reserve(vertices_.size());
  for (const Vertex* v : vertices_) {
    if (v == nullptr) throw std::invalid_argument("Edge: null vertex");
    jacobians_.emplace_back(Eigen::MatrixXd::Zero(residualDimension, v->dimension()));
  }
  for (size_t a = 0; a < vertices_.size(); ++a)
    for (size_t b = a + 1; b < vertices_.size(); ++b)
      if (vertices_[a] == vertices_[b]) throw std::invalid_argument("Edge: a vertex appears twice");
}

double Edge::squaredWhitenedNorm() const {
  evaluateError(residual_, nullptr);
  noise_.whiten(residual_);
  return residual_.squaredNorm();
}

double Edge::cost() const { return 0.5 * kernel_.rho(squaredWhitenedNorm()); }

void Edge::linearize() {
  evaluateError(residual_, &jacobians_);
  noise_.whiten(residual_);
  for (Eigen::MatrixXd& j : jacobians_) noise_.whiten(j);
  weight_ = kernel_.weight(residual_.squaredNorm());
}

}  // namespace gss::graph
