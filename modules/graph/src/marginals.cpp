#include <gss/graph/marginals.h>

#include <cholmod.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace gss::graph {

Marginals::Marginals(const NormalEquations& equations, const SparseCholesky& solver)
    : equations_(equations), solver_(solver) {}

namespace {

/** The factor's nodes for the sparse forward substitution: supernodes of a supernodal LL^T, or the
 *  columns of a simplicial LL^T (one-column nodes). Node k covers columns first(k) .. first(k) +
 *  columns(k) - 1; its rows (the node's own columns first, in order) and its dense column-major
 *  rows x columns block of L. */
class FactorNodes {
 public:
  explicit FactorNodes(const cholmod_factor* f) : f_(f), super_(f->is_super != 0) {}
  static bool usable(const cholmod_factor* f) {
    return f != nullptr && f->is_ll && f->xtype == CHOLMOD_REAL && f->minor == f->n;
  }
  int count() const { return super_ ? static_cast<int>(f_->nsuper) : static_cast<int>(f_->n); }
  int first(int k) const { return super_ ? static_cast<const int*>(f_->super)[k] : k; }
  int columns(int k) const { return super_ ? first(k + 1) - first(k) : 1; }
  int rows(int k) const {
    return super_ ? static_cast<const int*>(f_->pi)[k + 1] - static_cast<const int*>(f_->pi)[k]
                  : static_cast<const int*>(f_->nz)[k];
  }
  const int* rowIndices(int k) const {
    return super_ ? static_cast<const int*>(f_->s) + static_cast<const int*>(f_->pi)[k]
                  : static_cast<const int*>(f_->i) + static_cast<const int*>(f_->p)[k];
  }
  const double* block(int k) const {
    return static_cast<const double*>(f_->x) + (super_ ? static_cast<const int*>(f_->px)[k] : static_cast<const int*>(f_->p)[k]);
  }

 private:
  const cholmod_factor* f_;
  bool super_;
};

}  // namespace

void Marginals::forwardPaths(const std::vector<int>& unknowns, std::vector<Path>& paths, std::vector<double>& y) const {
  // One node of the path at a time: solve its diagonal block for its columns, then subtract its
  // below-diagonal block times them from the rows of its ancestors. `y` (n zeros) is the dense
  // work vector; it is zero again on return.
  const cholmod_factor* f = solver_.cholmodFactor();
  const FactorNodes nodes(f);
  const std::vector<int>& nodeOf = nodeOfColumn();
  const int n = static_cast<int>(f->n);
  y.resize(static_cast<size_t>(n), 0.0);
  paths.resize(unknowns.size());
  for (size_t c = 0; c < unknowns.size(); ++c) {
    Path& path = paths[c];
    path.nodes.clear();
    path.offsets.clear();
    path.values.clear();
    const int q = factorPosition_[static_cast<size_t>(unknowns[c])];
    y[static_cast<size_t>(q)] = 1.0;
    for (int k = nodeOf[static_cast<size_t>(q)]; k >= 0;) {
      const int k1 = nodes.first(k), ncol = nodes.columns(k), nrow = nodes.rows(k);
      const double* block = nodes.block(k);
      const int* rows = nodes.rowIndices(k);
      for (int j = 0; j < ncol; ++j) {
        double& yj = y[static_cast<size_t>(k1 + j)];
        if (yj == 0.0) continue;
        const double* col = block + static_cast<std::ptrdiff_t>(j) * nrow;
        yj /= col[j];
        for (int i = j + 1; i < nrow; ++i) y[static_cast<size_t>(rows[i])] -= col[i] * yj;
      }
      path.nodes.push_back(k);
      path.offsets.push_back(static_cast<int>(path.values.size()));
      for (int j = 0; j < ncol; ++j) {
        double& yj = y[static_cast<size_t>(k1 + j)];
        path.values.push_back(yj);
        yj = 0.0;  // every touched entry lies in a path node's columns: y is clean afterwards
      }
      // Parent in the elimination tree: the node of the smallest row below the diagonal block.
      int firstBelow = n;
      for (int i = ncol; i < nrow; ++i) firstBelow = std::min(firstBelow, rows[i]);
      k = firstBelow < n ? nodeOf[static_cast<size_t>(firstBelow)] : -1;
    }
  }
}

double Marginals::pathDot(const Path& pa, const Path& pb) const {
  // y_u . y_v over the nodes both paths share (from their lowest common ancestor up).
  const FactorNodes nodes(solver_.cholmodFactor());
  double sum = 0.0;
  for (size_t i = 0, j = 0; i < pa.nodes.size() && j < pb.nodes.size();) {
    if (pa.nodes[i] < pb.nodes[j]) {
      ++i;
    } else if (pb.nodes[j] < pa.nodes[i]) {
      ++j;
    } else {
      const int ncol = nodes.columns(pa.nodes[i]);
      const double* va = pa.values.data() + pa.offsets[i];
      const double* vb = pb.values.data() + pb.offsets[j];
      for (int k = 0; k < ncol; ++k) sum += va[k] * vb[k];
      ++i;
      ++j;
    }
  }
  return sum;
}

Eigen::MatrixXd Marginals::jointCovariance(const std::vector<const Vertex*>& vertices) const {
  std::vector<int> unknowns;
  for (const Vertex* v : vertices) {
    if (v->fixed() || v->stateOffset() < 0) throw std::invalid_argument("Marginals: vertex is fixed");
    for (int k = 0; k < v->dimension(); ++k) unknowns.push_back(v->stateOffset() + k);
  }
  if (!FactorNodes::usable(solver_.cholmodFactor())) return jointCovarianceByDenseSolves(unknowns);
  const int m = static_cast<int>(unknowns.size());
  // Paths kept from earlier calls; the others computed now (and kept while the budget lasts).
  std::vector<const Path*> path(static_cast<size_t>(m), nullptr);
  std::vector<int> missing;  // distinct unknowns without a kept path
  for (int a = 0; a < m; ++a) {
    const int u = unknowns[static_cast<size_t>(a)];
    path[static_cast<size_t>(a)] = cachedPath(u);
    if (!path[static_cast<size_t>(a)] && std::find(missing.begin(), missing.end(), u) == missing.end()) missing.push_back(u);
  }
  std::vector<Path> computed;
  std::vector<double> y;
  forwardPaths(missing, computed, y);
  if (!missing.empty() && pathIndex_.empty()) pathIndex_.assign(static_cast<size_t>(equations_.size()), -1);
  for (std::size_t k = 0; k < missing.size(); ++k) {
    const Path* p = &computed[k];
    if (pathValues_ + computed[k].values.size() <= kMaxCachedValues) {
      pathValues_ += computed[k].values.size();
      pathIndex_[static_cast<size_t>(missing[k])] = static_cast<int>(paths_.size());
      paths_.push_back(std::move(computed[k]));
      p = &paths_.back();
    }
    for (int a = 0; a < m; ++a)
      if (!path[static_cast<size_t>(a)] && unknowns[static_cast<size_t>(a)] == missing[k]) path[static_cast<size_t>(a)] = p;
  }
  Eigen::MatrixXd cov(m, m);
  for (int a = 0; a < m; ++a)
    for (int b = a; b < m; ++b) cov(a, b) = cov(b, a) = pathDot(*path[static_cast<size_t>(a)], *path[static_cast<size_t>(b)]);
  return cov;
}

const Marginals::Path* Marginals::cachedPath(int unknown) const {
  if (pathIndex_.empty()) return nullptr;
  const int k = pathIndex_[static_cast<size_t>(unknown)];
  return k >= 0 ? &paths_[static_cast<size_t>(k)] : nullptr;
}

void Marginals::forgetPaths() const {
  pathIndex_.clear();
  paths_.clear();
  pathValues_ = 0;
}

const std::vector<int>& Marginals::nodeOfColumn() const {
  if (!nodeOfColumn_.empty()) return nodeOfColumn_;
  const cholmod_factor* f = solver_.cholmodFactor();
  const FactorNodes nodes(f);
  const int n = static_cast<int>(f->n);
  nodeOfColumn_.resize(static_cast<size_t>(n));
  for (int k = 0; k < nodes.count(); ++k)
    for (int j = nodes.first(k); j < nodes.first(k) + nodes.columns(k); ++j) nodeOfColumn_[static_cast<size_t>(j)] = k;
  factorPosition_.resize(static_cast<size_t>(n));
  const int* perm = static_cast<const int*>(f->Perm);
  for (int k = 0; k < n; ++k) factorPosition_[static_cast<size_t>(perm ? perm[k] : k)] = k;
  return nodeOfColumn_;
}

Eigen::MatrixXd Marginals::jointCovarianceByDenseSolves(const std::vector<int>& unknowns) const {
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

/** Simplicial LL^T view of a CHOLMOD factor with sorted row indices (diagonal first): the factor
 *  itself (simplicial already, or a supernodal LL^T converted in place), else a converted copy. */
class SimplicialFactor {
 public:
  SimplicialFactor(cholmod_factor* source, cholmod_common* common) : common_(common) {
    if (source != nullptr && source->is_super && source->is_ll && source->xtype == CHOLMOD_REAL &&
        source->minor == source->n) {
      // A supernodal factor (a large problem, Factorization::BySize) is turned into a simplicial one
      // in place: the same L (its solves are unchanged) without a second nnz(L) copy next to it
      // (24 h of 1 Hz: 127 MB less at the output's marginals, which take 0.3 instead of 0.8 s).
      if (!cholmod_change_factor(CHOLMOD_REAL, 1, 0, 1, 1, source, common_))
        throw std::runtime_error("Marginals: cannot convert the CHOLMOD factor to simplicial LL^T");
      bindTo(source);
      sortColumns();
    }
    if (usableAsIs(source)) {  // the solver's own simplicial LL^T: read it in place, no copy
      factor_ = source;
      owned_ = false;
    } else {
      factor_ = cholmod_copy_factor(const_cast<cholmod_factor*>(source), common_);
      if (factor_ == nullptr || !cholmod_change_factor(CHOLMOD_REAL, 1, 0, 1, 1, factor_, common_))
        throw std::runtime_error("Marginals: cannot convert the CHOLMOD factor to simplicial LL^T");
    }
    bindTo(factor_);
    if (owned_) sortColumns();
  }
  ~SimplicialFactor() {
    if (owned_) cholmod_free_factor(&factor_, common_);
  }
  SimplicialFactor(const SimplicialFactor&) = delete;
  SimplicialFactor& operator=(const SimplicialFactor&) = delete;

  int n() const { return n_; }
  const int* colStart() const { return p_; }
  const int* rows() const { return i_; }
  const double* values() const { return x_; }
  /** L L^T = P H P^T: Perm[k] is the unknown at factor position k. */
  const int* permutation() const { return static_cast<const int*>(factor_->Perm); }

 private:
  void bindTo(cholmod_factor* f) {
    n_ = static_cast<int>(f->n);
    p_ = static_cast<int*>(f->p);
    i_ = static_cast<int*>(f->i);
    x_ = static_cast<double*>(f->x);
  }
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
  /** Simplicial LL^T, packed, monotonic, every column's rows ascending with the diagonal first. */
  static bool usableAsIs(const cholmod_factor* f) {
    if (f == nullptr || f->is_super || !f->is_ll || f->xtype != CHOLMOD_REAL || !f->is_monotonic) return false;
    const int* p = static_cast<const int*>(f->p);
    const int* nz = static_cast<const int*>(f->nz);
    const int* i = static_cast<const int*>(f->i);
    for (int j = 0; j < static_cast<int>(f->n); ++j) {
      if (p[j + 1] - p[j] != nz[j] || nz[j] < 1 || i[p[j]] != j) return false;
      if (!std::is_sorted(i + p[j] + 1, i + p[j + 1])) return false;
    }
    return true;
  }
  cholmod_common* common_;
  cholmod_factor* factor_ = nullptr;
  bool owned_ = true;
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
  int requested = 0;
  for (const Vertex* v : vertices) {
    if (v->fixed() || v->stateOffset() < 0) throw std::invalid_argument("Marginals: vertex is fixed");
    requested += v->dimension();
  }
  // A few blocks (the free arcs of a long session: 726 of 259k unknowns at 24 h): one forward path
  // per unknown costs far less than the selected inversion of the whole factor.
  if (FactorNodes::usable(solver_.cholmodFactor()) && 50LL * requested <= equations_.size()) {
    // (jointCovariance's: the paths are kept for the sets that usually follow, e.g. graph AR's.)
    std::vector<Eigen::MatrixXd> blocks;
    blocks.reserve(vertices.size());
    for (const Vertex* v : vertices) blocks.push_back(jointCovariance({v}));
    return blocks;
  }
  const bool converts = solver_.cholmodFactor() != nullptr && solver_.cholmodFactor()->is_super;
  const SimplicialFactor f(solver_.cholmodFactor(), solver_.cholmodCommon());
  if (converts) {  // the factor's nodes changed: the forward paths' indexes are rebuilt on demand
    nodeOfColumn_.clear();
    factorPosition_.clear();
    forgetPaths();
  }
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
