#include <gss/graph/normal_equations.h>

#include <algorithm>
#include <stdexcept>

namespace gss::graph {

namespace {
/** Slot index of the pair (i, j), i <= j, of an edge's local vertices. */
inline int pairIndex(int i, int j) { return j * (j + 1) / 2 + i; }
}  // namespace

NormalEquations::NormalEquations(Graph& graph) : graph_(graph) {
  const int n = graph_.numberUnknowns();
  if (n == 0) throw std::invalid_argument("NormalEquations: the graph has no free vertex");
  for (const auto& v : graph_.vertices())
    if (!v->fixed()) freeVertices_.push_back(v.get());
  gradient_ = Eigen::VectorXd::Zero(n);
  buildPattern();
}

// Pattern of the upper triangle, block by block. Free vertices are numbered in id order, so
// "lower offset" = "lower id". Column k of free vertex b holds, top to bottom: the rows of every
// lower neighbour a (sorted), then rows offset(b) .. offset(b)+k (the diagonal block's upper
// part). Hence a block (a, b) starts at the same position within every column of b, and each
// edge needs one integer per vertex pair (its slot) to add its blocks in place.
void NormalEquations::buildPattern() {
  const auto& vertices = graph_.vertices();
  std::vector<std::vector<int>> lowerNeighbours(vertices.size());
  for (const auto& e : graph_.edges()) {
    const auto& ev = e->vertices();
    for (size_t j = 0; j < ev.size(); ++j) {
      if (ev[j]->fixed()) continue;
      for (size_t i = 0; i < ev.size(); ++i) {
        if (i == j || ev[i]->fixed() || ev[i]->id() > ev[j]->id()) continue;
        lowerNeighbours[ev[j]->id()].push_back(ev[i]->id());
      }
    }
  }
  // Per free vertex: sorted unique lower neighbours and the row position where each one's block
  // starts inside the vertex's columns; the last position is the diagonal block's.
  std::vector<std::vector<int>> blockStart(vertices.size());
  long long nnz = 0;
  for (Vertex* b : freeVertices_) {
    auto& nb = lowerNeighbours[b->id()];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    auto& start = blockStart[b->id()];
    start.resize(nb.size() + 1);
    int rows = 0;
    for (size_t a = 0; a < nb.size(); ++a) {
      start[a] = rows;
      rows += vertices[nb[a]]->dimension();
    }
    start[nb.size()] = rows;
    const int d = b->dimension();
    nnz += static_cast<long long>(rows) * d + d * (d + 1) / 2;
  }
  if (nnz > 2000000000LL) throw std::length_error("NormalEquations: H too large for 32-bit indices");

  const int n = size();
  naturalOuter_.resize(static_cast<size_t>(n) + 1);
  naturalInner_.resize(static_cast<size_t>(nnz));
  int* outer = naturalOuter_.data();
  int* inner = naturalInner_.data();
  int p = 0;
  for (Vertex* b : freeVertices_) {
    const auto& nb = lowerNeighbours[b->id()];
    for (int k = 0; k < b->dimension(); ++k) {
      outer[b->stateOffset() + k] = p;
      for (int a : nb)
        for (int r = 0; r < vertices[a]->dimension(); ++r) inner[p++] = vertices[a]->stateOffset() + r;
      for (int r = 0; r <= k; ++r) inner[p++] = b->stateOffset() + r;
    }
  }
  outer[n] = p;

  // Slots of every edge.
  const auto& edges = graph_.edges();
  std::size_t total = 0;
  for (const auto& e : edges) total += e->vertices().size() * (e->vertices().size() + 1) / 2;
  slots_.assign(total, -1);
  slotStart_.resize(edges.size());
  std::size_t next = 0;
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const auto& ev = edges[k]->vertices();
    const int nv = static_cast<int>(ev.size());
    slotStart_[k] = next;
    int* slots = slots_.data() + next;
    next += static_cast<std::size_t>(nv * (nv + 1) / 2);
    for (int j = 0; j < nv; ++j) {
      for (int i = 0; i <= j; ++i) {
        if (ev[i]->fixed() || ev[j]->fixed()) continue;
        const Vertex* lo = ev[i]->id() < ev[j]->id() ? ev[i] : ev[j];
        const Vertex* hi = ev[i]->id() < ev[j]->id() ? ev[j] : ev[i];
        const auto& nb = lowerNeighbours[hi->id()];
        const auto& start = blockStart[hi->id()];
        int slot;
        if (i == j) {
          slot = start.back();
        } else {
          const auto it = std::lower_bound(nb.begin(), nb.end(), lo->id());
          slot = start[static_cast<size_t>(it - nb.begin())];
        }
        slots[pairIndex(i, j)] = slot;
      }
    }
  }
}

int NormalEquations::pinnedVertices() const {
  int n = 0;
  for (const Vertex* v : freeVertices_) n += v->fixed();
  return n;
}

bool NormalEquations::transferSlots(std::size_t edgeIndex, const Edge& to) {
  const Edge& from = *graph_.edges().at(edgeIndex);
  const auto& fv = from.vertices();
  const auto& tv = to.vertices();
  const int nf = static_cast<int>(fv.size()), nt = static_cast<int>(tv.size());
  std::vector<int> index(static_cast<size_t>(nt), -1);  // vertex of `to` -> its index in `from`
  for (int a = 0; a < nt; ++a) {
    for (int b = 0; b < nf; ++b)
      if (fv[static_cast<size_t>(b)] == tv[static_cast<size_t>(a)]) index[static_cast<size_t>(a)] = b;
    if (index[static_cast<size_t>(a)] < 0 && !tv[static_cast<size_t>(a)]->fixed()) return false;
  }
  const int* fromSlots = slots_.data() + slotStart_[edgeIndex];
  std::vector<int>& slots = transferScratch_;
  slots.assign(static_cast<size_t>(nt * (nt + 1) / 2), -1);
  for (int j = 0; j < nt; ++j)
    for (int i = 0; i <= j; ++i) {
      const int fi = index[static_cast<size_t>(i)], fj = index[static_cast<size_t>(j)];
      if (fi < 0 || fj < 0) continue;  // a fixed vertex: no block
      slots[static_cast<size_t>(pairIndex(i, j))] = fromSlots[pairIndex(std::min(fi, fj), std::max(fi, fj))];
    }
  // The new edge's vertices are (nearly always) a subset of the old one's: its slots fit in place.
  if (nt > nf) {
    slotStart_[edgeIndex] = slots_.size();
    slots_.resize(slots_.size() + slots.size());
  }
  std::copy(slots.begin(), slots.end(), slots_.begin() + static_cast<std::ptrdiff_t>(slotStart_[edgeIndex]));
  return true;
}

void NormalEquations::permute(const std::vector<int>& permutation, bool lower) {
  if (permuted()) throw std::logic_error("NormalEquations::permute: H is permuted already");
  const SparsePattern natural = pattern();
  const int n = size();
  std::vector<int> position(static_cast<size_t>(n), -1);  // unknown -> factor position
  bool valid = static_cast<int>(permutation.size()) == n;
  for (int k = 0; valid && k < n; ++k) {
    const int u = permutation[static_cast<size_t>(k)];
    valid = u >= 0 && u < n && position[static_cast<size_t>(u)] < 0;
    if (valid) position[static_cast<size_t>(u)] = k;
  }
  if (!valid) throw std::invalid_argument("NormalEquations::permute: not a permutation of the unknowns");
  // Natural entry (i, j), i <= j, is entry (a, b) = (position i, position j) of P H P^T: column
  // min(a, b), row max(a, b) of its lower triangle (swapped for the upper one).
  const int* outer = natural.outer;
  const int* inner = natural.inner;
  const int nnz = outer[n];
  const auto place = [&](int i, int j, int& column, int& row) {
    const int a = position[static_cast<size_t>(i)], b = position[static_cast<size_t>(j)];
    column = lower ? std::min(a, b) : std::max(a, b);
    row = lower ? std::max(a, b) : std::min(a, b);
  };
  std::vector<int> start(static_cast<size_t>(n) + 1, 0);
  int column, row;
  for (int j = 0; j < n; ++j)
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      place(inner[p], j, column, row);
      ++start[static_cast<size_t>(column) + 1];
    }
  for (int k = 0; k < n; ++k) start[static_cast<size_t>(k) + 1] += start[static_cast<size_t>(k)];
  std::vector<int> rows(static_cast<size_t>(nnz));
  {
    std::vector<int> next(start.begin(), start.end() - 1);
    for (int j = 0; j < n; ++j)
      for (int p = outer[j]; p < outer[j + 1]; ++p) {
        place(inner[p], j, column, row);
        rows[static_cast<size_t>(next[static_cast<size_t>(column)]++)] = row;
      }
  }
  // Rows ascending, as CHOLMOD's transposes leave them; then each natural entry's place in them.
  for (int k = 0; k < n; ++k) std::sort(rows.begin() + start[static_cast<size_t>(k)], rows.begin() + start[static_cast<size_t>(k) + 1]);
  permutedPosition_.resize(static_cast<size_t>(nnz));
  for (int j = 0; j < n; ++j)
    for (int p = outer[j]; p < outer[j + 1]; ++p) {
      place(inner[p], j, column, row);
      const auto first = rows.begin() + start[static_cast<size_t>(column)];
      permutedPosition_[static_cast<size_t>(p)] =
          static_cast<int>(std::lower_bound(first, rows.begin() + start[static_cast<size_t>(column) + 1], row) - rows.begin());
    }
  if (hessian_.nonZeros() == 0) {  // not assembled yet (the Optimizer's way): values start here
    std::vector<int>().swap(naturalInner_);
    hessian_.resize(n, n);
    hessian_.resizeNonZeros(nnz);
    std::fill(hessian_.valuePtr(), hessian_.valuePtr() + nnz, 0.0);
  } else {
    // Assembled: the new pattern goes into H's own arrays (same sizes), no second value array even
    // briefly; the values follow the cycles of the map.
    double* values = hessian_.valuePtr();
    std::vector<bool> moved(static_cast<size_t>(nnz), false);
    for (int first = 0; first < nnz; ++first) {
      double carried = values[first];
      for (int p = first; !moved[static_cast<size_t>(p)];) {
        moved[static_cast<size_t>(p)] = true;
        p = permutedPosition_[static_cast<size_t>(p)];
        std::swap(carried, values[p]);
      }
    }
  }
  std::copy(start.begin(), start.end(), hessian_.outerIndexPtr());
  std::copy(rows.begin(), rows.end(), hessian_.innerIndexPtr());
}

SparsePattern NormalEquations::pattern() const {
  if (permuted()) throw std::logic_error("NormalEquations::pattern: H is permuted");
  return {size(), naturalOuter_.data(), hessian_.nonZeros() > 0 ? hessian_.innerIndexPtr() : naturalInner_.data()};
}

void NormalEquations::allocateNaturalHessian() {
  // The pattern moves into H: it is held once.
  const int n = size();
  hessian_.resize(n, n);
  hessian_.resizeNonZeros(naturalOuter_.back());
  std::copy(naturalOuter_.begin(), naturalOuter_.end(), hessian_.outerIndexPtr());
  std::copy(naturalInner_.begin(), naturalInner_.end(), hessian_.innerIndexPtr());
  std::vector<int>().swap(naturalInner_);
}

double NormalEquations::assemble() {
  if (hessian_.nonZeros() == 0) allocateNaturalHessian();
  double* values = hessian_.valuePtr();
  return permuted() ? assembleInto(PermutedLayout{values, permutedPosition_.data()}) : assembleInto(NaturalLayout{values});
}

template <class Layout>
double NormalEquations::assembleInto(const Layout& h) {
  std::fill(hessian_.valuePtr(), hessian_.valuePtr() + hessian_.nonZeros(), 0.0);
  gradient_.setZero();
  double cost = 0.0;
  curvatureCorrectedEdges_ = 0;
  const auto& edges = graph_.edges();
  for (std::size_t k = 0; k < edges.size(); ++k) {
    Edge& e = *edges[k];
    Linearization& lin = workspace_.forEdge(e);
    e.linearize(lin);
    const double s = lin.residual.squaredNorm();
    cost += 0.5 * e.kernel().rho(s);
    const bool exact = exactRobustCurvature_ && e.kernel().linearInNorm(s);
    curvatureCorrectedEdges_ += exact;
    addEdge(e, slots_.data() + slotStart_[k], lin, exact, h);
  }
  // A vertex fixed after the pattern was built (pinned: e.g. an ambiguity held at its integer
  // between re-solves) keeps its unknowns: no edge adds to them (addEdge skips fixed vertices), and
  // a unit diagonal (the last entry of each of its columns) makes its step exactly zero and keeps
  // H positive definite; the rest of the system is that of the graph without the unknowns.
  const int* outer = naturalOuter();
  for (const Vertex* v : freeVertices_)
    if (v->fixed())
      for (int k = 0; k < v->dimension(); ++k) h[outer[v->stateOffset() + k + 1] - 1] = 1.0;
  return cost;
}

// H_ab += w J_a^T J_b (upper blocks only), g_a += w J_a^T r, into the precomputed slots. The
// blocks are m x d column-major (d = 1 or 3, m a few tens at most): plain dot products over their
// columns, without Eigen's dynamic-size GEMV dispatch per vertex pair (a phase group of m DDs has
// (m + 2)(m + 3) / 2 pairs; at 24 h of 1 Hz that overhead was most of an assembly).
template <class Layout>
void NormalEquations::addEdge(const Edge& e, const int* slots, Linearization& lin, bool exactCurvature, const Layout& h) {
  const auto& ev = e.vertices();
  const double w = e.irlsWeight();
  const int* outer = naturalOuter();
  double* gradient = gradient_.data();
  const int m = static_cast<int>(lin.residual.size());
  const double* residual = lin.residual.data();
  const auto dot = [m](const double* a, const double* b) {
    double sum = 0.0;
    for (int r = 0; r < m; ++r) sum += a[r] * b[r];
    return sum;
  };
  const int nv = static_cast<int>(ev.size());
  for (int j = 0; j < nv; ++j) {
    const Vertex* vj = ev[static_cast<size_t>(j)];
    if (vj->fixed()) continue;
    const double* jj = lin.jacobians[static_cast<size_t>(j)].data();
    for (int k = 0; k < vj->dimension(); ++k) gradient[vj->stateOffset() + k] += w * dot(jj + k * m, residual);
  }
  if (exactCurvature) projectOutResidual(lin);
  for (int j = 0; j < nv; ++j) {
    const Vertex* vj = ev[static_cast<size_t>(j)];
    if (vj->fixed()) continue;
    const double* jj = lin.jacobians[static_cast<size_t>(j)].data();
    const int oj = vj->stateOffset();
    const int dj = vj->dimension();
    for (int i = 0; i <= j; ++i) {
      const Vertex* vi = ev[static_cast<size_t>(i)];
      if (vi->fixed()) continue;
      const int slot = slots[pairIndex(i, j)];
      if (i == j) {
        for (int k = 0; k < dj; ++k) {
          const int column = outer[oj + k] + slot;
          for (int r = 0; r <= k; ++r) h[column + r] += w * dot(jj + r * m, jj + k * m);
        }
        continue;
      }
      const bool iLower = vi->id() < vj->id();
      const Vertex* lo = iLower ? vi : vj;
      const Vertex* hi = iLower ? vj : vi;
      const double* jLo = lin.jacobians[static_cast<size_t>(iLower ? i : j)].data();
      const double* jHi = lin.jacobians[static_cast<size_t>(iLower ? j : i)].data();
      const int dLo = lo->dimension();
      for (int k = 0; k < hi->dimension(); ++k) {
        const int column = outer[hi->stateOffset() + k] + slot;
        for (int r = 0; r < dLo; ++r) h[column + r] += w * dot(jLo + r * m, jHi + k * m);
      }
    }
  }
}

void NormalEquations::projectOutResidual(Linearization& lin) {
  const double s = lin.residual.squaredNorm();
  if (!(s > 0.0)) return;
  for (Eigen::MatrixXd& j : lin.jacobians) {
    projection_.noalias() = lin.residual.transpose() * j;  // reused: no allocation per edge
    projection_ /= s;
    j.noalias() -= lin.residual * projection_;
  }
}

void NormalEquations::getState(Eigen::VectorXd& x) const {
  x.resize(size());
  for (const Vertex* v : freeVertices_)
    x.segment(v->stateOffset(), v->dimension()) = Eigen::Map<const Eigen::VectorXd>(v->data(), v->dimension());
}

void NormalEquations::setState(const Eigen::VectorXd& x) {
  for (Vertex* v : freeVertices_)
    Eigen::Map<Eigen::VectorXd>(v->data(), v->dimension()) = x.segment(v->stateOffset(), v->dimension());
}

void NormalEquations::applyStep(const Eigen::VectorXd& dx) {
  for (Vertex* v : freeVertices_) v->plus(dx.data() + v->stateOffset());
}

}  // namespace gss::graph
