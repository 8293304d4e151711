#include <gss/graph/edge.h>

#include <stdexcept>

namespace gss::graph {

Edge::Edge(std::vector<Vertex*> vertices, int residualDimension, NoiseModel noise, RobustKernel kernel)
    : vertices_(std::move(vertices)), residualDimension_(residualDimension), noise_(std::move(noise)), kernel_(kernel) {
  if (noise_.dimension() != residualDimension)
    throw std::invalid_argument("Edge: noise model dimension differs from the residual's");
  vertices_.shrink_to_fit();
  for (const Vertex* v : vertices_)
    if (v == nullptr) throw std::invalid_argument("Edge: null vertex");
  for (size_t a = 0; a < vertices_.size(); ++a)
    for (size_t b = a + 1; b < vertices_.size(); ++b)
      if (vertices_[a] == vertices_[b]) throw std::invalid_argument("Edge: a vertex appears twice");
}

Edge::~Edge() = default;

double Edge::squaredWhitenedNorm() const {
  // Group edges have at most a few tens of rows: a stack buffer keeps cost evaluation off the heap.
  constexpr int kStackRows = 64;
  if (residualDimension_ <= kStackRows) {
    double buffer[kStackRows];
    Eigen::Map<Eigen::VectorXd> r(buffer, residualDimension_);
    evaluateError(r, nullptr);
    noise_.whiten(r);
    return r.squaredNorm();
  }
  Eigen::VectorXd r(residualDimension_);
  evaluateError(r, nullptr);
  noise_.whiten(r);
  return r.squaredNorm();
}

double Edge::cost() const { return 0.5 * kernel_.rho(squaredWhitenedNorm()); }

void Edge::linearize(Linearization& out) {
  // Blocks are zeroed first: an edge writes its non-zero entries only, as with blocks of its own.
  for (Eigen::MatrixXd& j : out.jacobians) j.setZero();
  evaluateError(out.residual, &out.jacobians);
  noise_.whiten(out.residual);
  for (Eigen::MatrixXd& j : out.jacobians) noise_.whiten(j);
  weight_ = kernel_.weight(out.residual.squaredNorm());
}

void Edge::linearize() {
  if (!own_) own_ = std::make_unique<Linearization>();
  own_->shapeFor(*this);
  linearize(*own_);
}

const Eigen::VectorXd& Edge::whitenedResidual() const {
  if (!own_) throw std::logic_error("Edge::whitenedResidual before linearize()");
  return own_->residual;
}

const Eigen::MatrixXd& Edge::whitenedJacobian(int vertexIndex) const {
  if (!own_) throw std::logic_error("Edge::whitenedJacobian before linearize()");
  return own_->jacobians[static_cast<size_t>(vertexIndex)];
}

void Linearization::shapeFor(const Edge& e) {
  const int m = e.residualDimension();
  if (residual.size() != m) residual.resize(m);
  const auto& v = e.vertices();
  jacobians.resize(v.size());
  for (size_t k = 0; k < v.size(); ++k)
    if (jacobians[k].rows() != m || jacobians[k].cols() != v[k]->dimension()) jacobians[k].resize(m, v[k]->dimension());
}

bool LinearizationWorkspace::matches(const std::vector<int>& shape, const Edge& e) {
  const auto& v = e.vertices();
  if (shape.size() != v.size() + 1 || shape[0] != e.residualDimension()) return false;
  for (size_t k = 0; k < v.size(); ++k)
    if (shape[k + 1] != v[k]->dimension()) return false;
  return true;
}

Linearization& LinearizationWorkspace::forEdge(const Edge& e) {
  if (last_ < entries_.size() && matches(entries_[last_]->shape, e)) return entries_[last_]->linearization;
  for (size_t k = 0; k < entries_.size(); ++k)
    if (matches(entries_[k]->shape, e)) {
      last_ = k;
      return entries_[k]->linearization;
    }
  auto entry = std::make_unique<Entry>();
  entry->shape.push_back(e.residualDimension());
  for (const Vertex* v : e.vertices()) entry->shape.push_back(v->dimension());
  entry->linearization.shapeFor(e);
  entries_.push_back(std::move(entry));
  last_ = entries_.size() - 1;
  return entries_.back()->linearization;
}

}  // namespace gss::graph
