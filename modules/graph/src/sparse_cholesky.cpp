#include <gss/graph/sparse_cholesky.h>

#include <Eigen/CholmodSupport>
#include <mutex>
#include <stdexcept>

namespace gss::graph {

namespace {
std::mutex& orderingMutex() {
  static std::mutex m;
  return m;
}
}  // namespace

const char* orderingName(Ordering o) {
  switch (o) {
    case Ordering::CholmodDefault: return "default";
    case Ordering::Amd: return "AMD";
    case Ordering::Metis: return "METIS";
    case Ordering::Nesdis: return "NESDIS";
    case Ordering::Natural: return "natural";
  }
  return "?";
}

const char* cholmodOrderingName(int cholmodOrdering) {
  switch (cholmodOrdering) {
    case CHOLMOD_NATURAL: return "natural";
    case CHOLMOD_GIVEN: return "given";
    case CHOLMOD_AMD: return "AMD";
    case CHOLMOD_METIS: return "METIS";
    case CHOLMOD_NESDIS: return "NESDIS";
    case CHOLMOD_COLAMD: return "COLAMD";
    case CHOLMOD_POSTORDERED: return "postordered";
  }
  return "none";
}

/** Eigen's CHOLMOD LL^T (simplicial or supernodal), with its factor exposed for Marginals and an
 *  analysis with a given permutation. */
class SparseCholesky::Impl : public Eigen::CholmodDecomposition<SparseCholesky::SparseMatrix, Eigen::Upper> {
 public:
  explicit Impl(Factorization kind) {
    cholmod_common& c = cholmod();
    c.supernodal = kind == Factorization::Supernodal ? CHOLMOD_SUPERNODAL
                   : kind == Factorization::Auto     ? CHOLMOD_AUTO
                                                     : CHOLMOD_SIMPLICIAL;  // BySize: set per analysis (guessBySize)
    // Always LL^T in the end (Marginals reads L's columns / supernodes), packed and monotonic;
    // a supernodal factor stays supernodal.
    c.final_asis = 0;
    c.final_ll = 1;
    c.final_super = 1;
    c.final_pack = 1;
    c.final_monotonic = 1;
  }
  cholmod_factor* factor() const { return m_cholmodFactor; }
  cholmod_common* common() const { return &const_cast<Impl*>(this)->cholmod(); }
  /** Eigen's analyzePattern from a pattern: cholmod_analyze (the configured ordering), or with a
   *  given fill-reducing permutation (CHOLMOD_GIVEN, postordered). */
  void analyzeUpper(const SparsePattern& upper, std::vector<int>* permutation) {
    if (m_cholmodFactor) {
      cholmod_free_factor(&m_cholmodFactor, &cholmod());
      m_cholmodFactor = nullptr;
    }
    cholmod_common& c = cholmod();
    cholmod_sparse a = view(upper);
    if (permutation == nullptr) {
      // METIS (CHOLMOD's METIS and NESDIS orderings) keeps its random generator in process-wide
      // state, reseeded at every call: analyses in concurrent segment workers interleaved it, and
      // the orderings, hence the last bits of the solution, depended on the timing (test
      // SegmentedGssmSolver.TheOutputIsTheSameForAnyNumberOfWorkers failed 2-4 runs in 80).
      std::lock_guard<std::mutex> lock(orderingMutex());
      m_cholmodFactor = cholmod_analyze(&a, &c);
    } else {
      const int nmethods = c.nmethods, ordering = c.method[0].ordering;
      c.nmethods = 1;
      c.method[0].ordering = CHOLMOD_GIVEN;
      m_cholmodFactor = cholmod_analyze_p(&a, permutation->data(), nullptr, 0, &c);
      c.nmethods = nmethods;
      c.method[0].ordering = ordering;
    }
    m_isInitialized = true;
    m_info = Eigen::Success;
    m_analysisIsOk = true;
    m_factorizationIsOk = false;
  }
  /** Back to the symbolic factor of the analysis (simplicial or supernodal as it was). */
  void releaseValues() {
    cholmod_factor* f = m_cholmodFactor;
    if (f == nullptr || f->xtype == CHOLMOD_PATTERN) return;
    if (!cholmod_change_factor(CHOLMOD_PATTERN, f->is_ll, f->is_super, 1, 1, f, &cholmod()))
      throw std::runtime_error("SparseCholesky: cannot free the factor's values");
    m_factorizationIsOk = false;
  }
  /** The pattern as CHOLMOD's symmetric upper-stored, pattern-only matrix (no values). */
  static cholmod_sparse view(const SparsePattern& upper) {
    cholmod_sparse a{};
    a.nrow = a.ncol = static_cast<size_t>(upper.n);
    a.nzmax = static_cast<size_t>(upper.outer[upper.n]);
    a.p = const_cast<int*>(upper.outer);
    a.i = const_cast<int*>(upper.inner);
    a.stype = 1;
    a.itype = CHOLMOD_INT;
    a.xtype = CHOLMOD_PATTERN;
    a.dtype = CHOLMOD_DOUBLE;
    a.sorted = 1;
    a.packed = 1;
    return a;
  }
  /** cholmod_factorize_p's symmetric path after its copy S of H: S = tril(P H P^T) into
   *  cholmod_super_numeric, or S = triu(P H P^T) into cholmod_rowfac, then the conversion the
   *  final_* settings ask for (final_resymbol is left off here, as CHOLMOD's default). */
  bool factorizeTriangle(const SparseCholesky::SparseMatrix& triangle, double shift) {
    cholmod_common& c = cholmod();
    cholmod_factor* f = m_cholmodFactor;
    cholmod_sparse s = Eigen::viewAsCholmod(triangle);
    s.stype = f->is_super ? -1 : 1;
    double beta[2] = {shift, 0.0};
    const size_t n = f->n, nsuper = f->is_super ? f->nsuper : 0;
    c.status = CHOLMOD_OK;
    if (!cholmod_allocate_work(n, 2 * n + 2 * nsuper, 0, &c)) return false;
    if (f->is_super) {
      cholmod_super_numeric(&s, nullptr, beta, f, &c);
      if (c.status >= CHOLMOD_OK && !c.final_asis)
        cholmod_change_factor(f->xtype, c.final_ll, c.final_super, c.final_pack, c.final_monotonic, f, &c);
    } else {
      const int grow2 = c.grow2;
      f->is_ll = c.final_ll ? 1 : 0;
      if (f->xtype == CHOLMOD_PATTERN && c.final_pack) c.grow2 = 0;  // exactly the space required
      cholmod_rowfac(&s, nullptr, beta, 0, n, f, &c);
      c.grow2 = grow2;
      if (c.status >= CHOLMOD_OK && !c.final_asis)
        cholmod_change_factor(f->xtype, f->is_ll, 0, c.final_pack, c.final_monotonic, f, &c);
    }
    m_info = f->minor == f->n ? Eigen::Success : Eigen::NumericalIssue;
    m_factorizationIsOk = true;
    return m_info == Eigen::Success;
  }
};

SparseCholesky::SparseCholesky(Ordering ordering, Factorization kind, double supernodalMinFactorNonZeros)
    : impl_(std::make_unique<Impl>(kind)),
      ordering_(ordering),
      kind_(kind),
      supernodalMinFactorNonZeros_(supernodalMinFactorNonZeros) {
  cholmod_common& c = impl_->cholmod();
  c.print = 0;  // "not positive definite" is reported through factorize()'s result, not stderr
  if (ordering == Ordering::CholmodDefault) return;
  c.nmethods = 1;
  switch (ordering) {
    case Ordering::Amd: c.method[0].ordering = CHOLMOD_AMD; break;
    case Ordering::Metis: c.method[0].ordering = CHOLMOD_METIS; break;
    case Ordering::Nesdis: c.method[0].ordering = CHOLMOD_NESDIS; break;
    case Ordering::Natural: c.method[0].ordering = CHOLMOD_NATURAL; break;
    case Ordering::CholmodDefault: break;
  }
  c.postorder = 1;
}

SparseCholesky::~SparseCholesky() = default;

SparsePattern SparseCholesky::patternOf(const SparseMatrix& upperH) {
  if (!upperH.isCompressed()) throw std::invalid_argument("SparseCholesky: H not in compressed form");
  return {static_cast<int>(upperH.cols()), upperH.outerIndexPtr(), upperH.innerIndexPtr()};
}

void SparseCholesky::analyze(const SparseMatrix& upperH) { analyze(patternOf(upperH)); }

void SparseCholesky::analyze(const SparseMatrix& upperH, std::vector<int> permutation) {
  analyze(patternOf(upperH), std::move(permutation));
}

void SparseCholesky::analyze(const SparsePattern& upper) {
  guessBySize(upper);
  impl_->analyzeUpper(upper, nullptr);
  if (impl_->factor() == nullptr) throw std::runtime_error("SparseCholesky: CHOLMOD analysis failed");
  computedOrdering_ = impl_->factor()->ordering;
  chooseBySize(upper);
  analyzed_ = true;
  ++analyzeCount_;
}

void SparseCholesky::analyze(const SparsePattern& upper, std::vector<int> permutation) {
  const int n = upper.n;
  std::vector<char> seen(static_cast<size_t>(n), 0);
  bool valid = static_cast<int>(permutation.size()) == n;
  for (size_t k = 0; valid && k < permutation.size(); ++k) {
    const int u = permutation[k];
    valid = u >= 0 && u < n && !seen[static_cast<size_t>(u)];
    if (valid) seen[static_cast<size_t>(u)] = 1;
  }
  if (!valid) throw std::invalid_argument("SparseCholesky::analyze: not a permutation of the unknowns");
  guessBySize(upper);
  impl_->analyzeUpper(upper, &permutation);
  if (impl_->factor() == nullptr) throw std::runtime_error("SparseCholesky: CHOLMOD analysis failed");
  chooseBySize(upper);
  analyzed_ = true;
  ++analyzeCount_;
}

void SparseCholesky::guessBySize(const SparsePattern& upper) {
  if (kind_ != Factorization::BySize) return;
  // nnz(L) is known only after an analysis; these graphs fill little (24 h: nnz(L) = 1.3 nnz(H)),
  // so nnz(H) guesses the kind, and chooseBySize redoes the analysis (with its permutation) only
  // when the guess was wrong.
  impl_->common()->supernodal =
      double(upper.outer[upper.n]) >= 0.25 * supernodalMinFactorNonZeros_ ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
}

void SparseCholesky::chooseBySize(const SparsePattern& upper) {
  if (kind_ != Factorization::BySize) return;
  const bool super = impl_->common()->lnz >= supernodalMinFactorNonZeros_;
  if (super == supernodal()) return;
  // A symbolic analysis with a given permutation is cheap (0.14 s simplicial, 0.23 s supernodal at
  // nnz(L) 10.6M): no second ordering is computed.
  std::vector<int> p = permutation();
  impl_->common()->supernodal = super ? CHOLMOD_SUPERNODAL : CHOLMOD_SIMPLICIAL;
  impl_->analyzeUpper(upper, &p);
  if (impl_->factor() == nullptr) throw std::runtime_error("SparseCholesky: CHOLMOD analysis failed");
}

bool SparseCholesky::supernodal() const { return impl_->factor() != nullptr && impl_->factor()->is_super != 0; }

std::vector<int> SparseCholesky::permutation() const {
  const cholmod_factor* f = impl_->factor();
  if (f == nullptr) return {};
  const int* perm = static_cast<const int*>(f->Perm);
  std::vector<int> p(static_cast<size_t>(f->n));
  for (size_t k = 0; k < p.size(); ++k) p[k] = perm ? perm[k] : static_cast<int>(k);
  return p;
}

bool SparseCholesky::factorize(const SparseMatrix& upperH, double shift) {
  if (!analyzed_) throw std::logic_error("SparseCholesky::factorize before analyze");
  impl_->setShift(shift);
  impl_->factorize(upperH);
  ++factorizeCount_;
  return impl_->info() == Eigen::Success;
}

bool SparseCholesky::factorizePermuted(const SparseMatrix& triangle, double shift) {
  if (!analyzed_) throw std::logic_error("SparseCholesky::factorizePermuted before analyze");
  if (triangle.rows() != static_cast<Eigen::Index>(impl_->factor()->n) || triangle.cols() != triangle.rows())
    throw std::invalid_argument("SparseCholesky::factorizePermuted: matrix and factor sizes differ");
  ++factorizeCount_;
  return impl_->factorizeTriangle(triangle, shift);
}

void SparseCholesky::releaseFactor() { impl_->releaseValues(); }

void SparseCholesky::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const { x = impl_->solve(b); }

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& b) const { return impl_->solve(b); }

double SparseCholesky::factorNonZeros() const { return impl_->common()->lnz; }
double SparseCholesky::factorFlops() const { return impl_->common()->fl; }
int SparseCholesky::selectedOrdering() const { return impl_->factor() ? impl_->factor()->ordering : -1; }

cholmod_factor_struct* SparseCholesky::cholmodFactor() const { return impl_->factor(); }
cholmod_common_struct* SparseCholesky::cholmodCommon() const { return impl_->common(); }

}  // namespace gss::graph
