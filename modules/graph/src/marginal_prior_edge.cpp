#include <gss/graph/marginal_prior_edge.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <stdexcept>

namespace gss::graph {

namespace {
int totalDimension(const std::vector<Vertex*>& vertices) {
  int n = 0;
  for (const Vertex* v : vertices) n += v ? v->dimension() : 0;
  return n;
}
}  // namespace

MarginalPriorEdge::SquareRoot MarginalPriorEdge::squareRoot(const Eigen::MatrixXd& H, const Eigen::VectorXd& b) {
  if (H.rows() != H.cols() || H.rows() != b.size() || H.rows() == 0)
    throw std::invalid_argument("MarginalPriorEdge: information and vector sizes differ");
  if (!H.allFinite() || !b.allFinite()) throw std::invalid_argument("MarginalPriorEdge: non-finite information");
  // H = V Lambda V^T; R = Lambda^1/2 V^T over the eigenvalues that carry information.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (H + H.transpose()));
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const double floor = 1e-12 * std::max(0.0, lambda(lambda.size() - 1));
  int first = 0;
  while (first < lambda.size() && !(lambda(first) > floor)) ++first;
  const int rank = int(lambda.size()) - first;
  if (rank == 0) throw std::invalid_argument("MarginalPriorEdge: the information has no positive eigenvalue");
  SquareRoot f;
  f.R.resize(rank, H.cols());
  f.d.resize(rank);
  for (int k = 0; k < rank; ++k) {
    const double s = std::sqrt(lambda(first + k));
    const auto v = eig.eigenvectors().col(first + k);
    f.R.row(k) = s * v.transpose();
    f.d(k) = v.dot(b) / s;
  }
  return f;
}

MarginalPriorEdge::MarginalPriorEdge(std::vector<Vertex*> vertices, const Eigen::MatrixXd& information,
                                     const Eigen::VectorXd& informationVector, const Eigen::VectorXd& linearizationPoint)
    : MarginalPriorEdge(vertices, squareRoot(information, informationVector), linearizationPoint) {}

MarginalPriorEdge::MarginalPriorEdge(std::vector<Vertex*> vertices, SquareRoot factor,
                                     const Eigen::VectorXd& linearizationPoint)
    : Edge(std::move(vertices), int(factor.R.rows()), NoiseModel::isotropic(int(factor.R.rows()), 1.0)),
      R_(std::move(factor.R)),
      d_(std::move(factor.d)),
      x0_(linearizationPoint) {
  if (totalDimension(this->vertices()) != R_.cols() || x0_.size() != R_.cols())
    throw std::invalid_argument("MarginalPriorEdge: vertex dimensions differ from the information's");
  if (!x0_.allFinite()) throw std::invalid_argument("MarginalPriorEdge: non-finite linearisation point");
}

void MarginalPriorEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  // r = R (x - x0) - d, column block by block (no stacked copy of x).
  r = -d_;
  int col = 0;
  for (std::size_t k = 0; k < vertices().size(); ++k) {
    const Vertex* v = vertices()[k];
    const int dim = v->dimension();
    for (int c = 0; c < dim; ++c) r += R_.col(col + c) * (v->data()[c] - x0_(col + c));
    if (J) (*J)[k] = R_.middleCols(col, dim);
    col += dim;
  }
}

DensePrior marginalizeVertices(const std::vector<Edge*>& edges, const std::vector<const Vertex*>& eliminated) {
  // Dense numbering: eliminated vertices first, then the kept free ones in order of appearance.
  std::vector<const Vertex*> order(eliminated.begin(), eliminated.end());
  for (const Vertex* v : eliminated)
    if (!v || v->fixed()) throw std::invalid_argument("marginalizeVertices: an eliminated vertex is fixed or null");
  DensePrior prior;
  for (const Edge* e : edges)
    for (Vertex* v : e->vertices())
      if (!v->fixed() && std::find(order.begin(), order.end(), v) == order.end()) {
        order.push_back(v);
        prior.vertices.push_back(v);
      }
  std::vector<int> offset(order.size() + 1, 0);
  for (std::size_t i = 0; i < order.size(); ++i) offset[i + 1] = offset[i] + order[i]->dimension();
  const int m = offset[eliminated.size()], n = offset.back();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  std::vector<char> touched(eliminated.size(), 0);
  LinearizationWorkspace workspace;
  std::vector<int> at;  // dense index of each of the edge's vertices (-1: fixed)
  for (Edge* e : edges) {
    Linearization& lin = workspace.forEdge(*e);
    e->linearize(lin);
    const double w = e->irlsWeight();
    at.clear();
    for (const Vertex* v : e->vertices()) {
      const std::size_t i = std::size_t(std::find(order.begin(), order.end(), v) - order.begin());
      at.push_back(v->fixed() ? -1 : offset[i]);
      if (i < eliminated.size()) touched[i] = 1;
    }
    for (std::size_t a = 0; a < at.size(); ++a) {
      if (at[a] < 0) continue;
      const Eigen::MatrixXd& Ja = lin.jacobians[a];
      g.segment(at[a], Ja.cols()) += w * Ja.transpose() * lin.residual;
      for (std::size_t c = 0; c < at.size(); ++c)
        if (at[c] >= 0) H.block(at[a], at[c], Ja.cols(), lin.jacobians[c].cols()) += w * Ja.transpose() * lin.jacobians[c];
    }
  }
  if (std::find(touched.begin(), touched.end(), 0) != touched.end())
    throw std::invalid_argument("marginalizeVertices: an eliminated vertex is touched by no edge");
  const int k = n - m;
  prior.linearizationPoint.resize(k);
  for (std::size_t i = eliminated.size(), col = 0; i < order.size(); ++i)
    for (int c = 0; c < order[i]->dimension(); ++c) prior.linearizationPoint(long(col++)) = order[i]->data()[c];
  // H_mm^-1 H_mk and H_mm^-1 g_m by one factorisation; a singular H_mm (an eliminated arc whose
  // only group was down-weighted to nothing) by the pseudo-inverse: a direction without
  // information passes none on.
  if (k == 0 || m == 0) {  // nothing kept (or nothing eliminated): no Schur complement to form
    prior.information = H.bottomRightCorner(k, k);
    prior.informationVector = -g.tail(k);
    return prior;
  }
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  const Eigen::LLT<Eigen::MatrixXd> llt(H.topLeftCorner(m, m));
  if (llt.info() == Eigen::Success) {
    X = llt.solve(H.topRightCorner(m, k));
    y = llt.solve(g.head(m));
  } else {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H.topLeftCorner(m, m));
    if (eig.info() != Eigen::Success) throw std::runtime_error("marginalizeVertices: eigen decomposition failed");
    const Eigen::VectorXd& lambda = eig.eigenvalues();
    const double floor = 1e-12 * std::max(0.0, lambda.maxCoeff());
    Eigen::VectorXd inv(m);
    for (int i = 0; i < m; ++i) inv(i) = lambda(i) > floor ? 1.0 / lambda(i) : 0.0;
    const Eigen::MatrixXd pinv = eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
    X = pinv * H.topRightCorner(m, k);
    y = pinv * g.head(m);
  }
  prior.information = H.bottomRightCorner(k, k) - H.bottomLeftCorner(k, m) * X;
  prior.information = 0.5 * (prior.information + prior.information.transpose());
  prior.informationVector = -(g.tail(k) - H.bottomLeftCorner(k, m) * y);
  return prior;
}

bool removeCommonShift(Eigen::MatrixXd& H, Eigen::VectorXd& b, const std::vector<int>& shifted) {
  const int n = int(b.size());
  if (H.rows() != n || H.cols() != n) throw std::invalid_argument("removeCommonShift: information and vector sizes differ");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);
  for (int i : shifted) {
    if (i < 0 || i >= n) throw std::invalid_argument("removeCommonShift: index outside the prior");
    u(i) = 1.0;
  }
  const Eigen::VectorXd Hu = H * u;
  const double uHu = u.dot(Hu);
  if (!(uHu > 1e-12 * std::max(1.0, H.diagonal().maxCoeff()))) return false;
  const double ub = u.dot(b);
  H -= Hu * Hu.transpose() / uHu;
  H = 0.5 * (H + H.transpose());
  b -= Hu * (ub / uHu);
  return true;
}

}  // namespace gss::graph
