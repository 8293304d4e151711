#include <gss/graph/marginals.h>

#include <cholmod.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace gss::graph {

Marginals::Marginals(const NormalEquations& equations, const SparseCholesky& solver)
    : equations_(equations), solver_(solver) {}

Eigen::MatrixXd Marginals::jointCovariance(const std::vector<const Vertex*>& vertices) const {
  std::vector<int> unknowns;
  for (const Vertex* v : vertices) {
    if (v->fixed() || v->stateOffset() < 0) throw std::invalid_argument("Marginals: vertex is fixed");
    for (int k = 0; k < v->dimension(); ++k) unknowns.push_back(v->stateOffset() + k);
  }
  const int n = equations_.size();
  const int m = static_cast<int>(unknowns.size());
  Eigen::MatrixXd cov(m, m);
  // Columns of H^-1 for the chosen unknowns, in chunks (memory n x chunk): H X = E.
  constexpr int kChunk = 32;
  for (int c0 = 0; c0 < m; c0 += kChunk) {
    const int nc = std::min(kChunk, m - c0);
    Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n, nc);
    for (int c = 0; c < nc; ++c) e(unknowns[static_cast<size_t>(c0 + c)], c) = 1.0;
    const Eigen::MatrixXd x = solver_.solve(e);
    for (int r = 0; r < m; ++r) cov.row(r).segment(c0, nc) = x.row(unknowns[static_cast<size_t>(r)]);
  }
  return 0.5 * (cov + cov.transpose());
}

namespace {

/** Simplicial copy of a CHOLMOD factor with sorted row indices (diagonal first). */
class SimplicialFactor {
 public:
  SimplicialFactor(const cholmod_factor* source, cholmod_common* common) : common_(common) {
    factor_ = cholmod_copy_factor(const_cast<cholmod_factor*>(source), common_);
    if (factor_ == nullptr || !cholmod_change_factor(CHOLMOD_REAL, 1, 0, 1, 1, factor_, common_))
      throw std::runtime_error("Marginals: cannot convert the CHOLMOD factor to simplicial LL^T");
    n_ = static_cast<int>(factor_->n);
    p_ = static_cast<int*>(factor_->p);
    i_ = static_cast<int*>(factor_->i);
    x_ = static_cast<double*>(factor_->x);
    sortColumns();
  }
  ~SimplicialFactor() { cholmod_free_factor(&factor_, common_); }
  SimplicialFactor(const SimplicialFactor&) = delete;
  SimplicialFactor& operator=(const SimplicialFactor&) = delete;

  int n() const { return n_; }
  const int* colStart() const { return p_; }
  const int* rows() const { return i_; }
  const double* values() const { return x_; }
  /** L L^T = P H P^T: Perm[k] is the unknown at factor position k. */
  const int* permutation() const { return static_cast<const int*>(factor_->Perm); }

 private:
  void sortColumns() {
    std::vector<std::pair<int, double>> buffer;
    for (int j = 0; j < n_; ++j) {
      const int p0 = p_[j], p1 = p_[j + 1];
      if (p1 <= p0 || i_[p0] != j) throw std::runtime_error("Marginals: factor column without leading diagonal");
      if (std::is_sorted(i_ + p0 + 1, i_ + p1)) continue;
      buffer.clear();
      for (int p = p0 + 1; p < p1; ++p) buffer.emplace_back(i_[p], x_[p]);
      std::sort(buffer.begin(), buffer.end());
      for (int p = p0 + 1; p < p1; ++p) {
        i_[p] = buffer[static_cast<size_t>(p - p0 - 1)].first;
        x_[p] = buffer[static_cast<size_t>(p - p0 - 1)].second;
      }
    }
  }
  cholmod_common* common_;
  cholmod_factor* factor_ = nullptr;
  int n_ = 0;
  int* p_ = nullptr;
  int* i_ = nullptr;
  double* x_ = nullptr;
};

/** Takahashi recursion: Z = (L L^T)^-1 on the pattern of L, stored parallel to L's values.
 *  For each k in struct(j), a merge walk of column k against struct(j) finds every Z(i, k),
 *  i in struct(j), i > k, which feeds both acc[i] (term L_kj Z_ki) and acc[k] (term L_ij Z_ik). */
std::vector<double> takahashiInverse(const SimplicialFactor& f) {
  const int* lp = f.colStart();
  const int* li = f.rows();
  const double* lx = f.values();
  std::vector<double> z(static_cast<size_t>(lp[f.n()]), 0.0);
  std::vector<double> acc;
  for (int j = f.n() - 1; j >= 0; --j) {
    const int p0 = lp[j];
    const int m = lp[j + 1] - p0 - 1;  // |struct(j)|
    const int* rowsJ = li + p0 + 1;
    const double* valuesJ = lx + p0 + 1;
    acc.assign(static_cast<size_t>(m), 0.0);
    for (int a = 0; a < m; ++a) {
      const int k = rowsJ[a];
      acc[static_cast<size_t>(a)] += valuesJ[a] * z[static_cast<size_t>(lp[k])];
      int q = lp[k] + 1;
      const int qEnd = lp[k + 1];
      for (int b = a + 1; b < m; ++b) {
        while (q < qEnd && li[q] < rowsJ[b]) ++q;
        if (q == qEnd || li[q] != rowsJ[b])
          throw std::logic_error("Marginals: factor pattern not closed (Takahashi needs it)");
        const double zik = z[static_cast<size_t>(q)];
        acc[static_cast<size_t>(b)] += valuesJ[a] * zik;
        acc[static_cast<size_t>(a)] += valuesJ[b] * zik;
      }
    }
    const double ljj = lx[p0];
    double sum = 0.0;
    for (int a = 0; a < m; ++a) {
      const double zij = -acc[static_cast<size_t>(a)] / ljj;
      z[static_cast<size_t>(p0 + 1 + a)] = zij;
      sum += valuesJ[a] * zij;
    }
    z[static_cast<size_t>(p0)] = 1.0 / (ljj * ljj) - sum / ljj;
  }
  return z;
}

}  // namespace

std::vector<Eigen::MatrixXd> Marginals::blockDiagonal(const std::vector<const Vertex*>& vertices) const {
  const SimplicialFactor f(solver_.cholmodFactor(), solver_.cholmodCommon());
  const std::vector<double> z = takahashiInverse(f);
  std::vector<int> position(static_cast<size_t>(f.n()));  // unknown -> factor position
  for (int k = 0; k < f.n(); ++k) position[static_cast<size_t>(f.permutation()[k])] = k;
  auto entry = [&](int u, int v) {
    const int a = std::min(position[static_cast<size_t>(u)], position[static_cast<size_t>(v)]);
    const int b = std::max(position[static_cast<size_t>(u)], position[static_cast<size_t>(v)]);
    const int* begin = f.rows() + f.colStart()[a];
    const int* end = f.rows() + f.colStart()[a + 1];
    const int* it = a == b ? begin : std::lower_bound(begin + 1, end, b);
    if (it == end || *it != b) throw std::logic_error("Marginals: block outside the factor's pattern");
    return z[static_cast<size_t>(it - f.rows())];
  };
  std::vector<Eigen::MatrixXd> blocks;
  blocks.reserve(vertices.size());
  for (const Vertex* v : vertices) {
    if (v->fixed() || v->stateOffset() < 0) throw std::invalid_argument("Marginals: vertex is fixed");
    const int d = v->dimension(), o = v->stateOffset();
    Eigen::MatrixXd block(d, d);
    for (int r = 0; r < d; ++r)
      for (int c = 0; c <= r; ++c) block(r, c) = block(c, r) = entry(o + r, o + c);
    blocks.push_back(block);
  }
  return blocks;
}

}  // namespace gss::graph
