#include <gss/graph/sparse_cholesky.h>

#include <Eigen/CholmodSupport>
#include <stdexcept>

namespace gss::graph {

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

/** Eigen's supernodal CHOLMOD LL^T, with its factor exposed for the selected inversion. */
class SparseCholesky::Impl : public Eigen::CholmodSupernodalLLT<SparseCholesky::SparseMatrix, Eigen::Upper> {
 public:
  cholmod_factor* factor() const { return m_cholmodFactor; }
  cholmod_common* common() const { return &const_cast<Impl*>(this)->cholmod(); }
};

SparseCholesky::SparseCholesky(Ordering ordering) : impl_(std::make_unique<Impl>()), ordering_(ordering) {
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

void SparseCholesky::analyze(const SparseMatrix& upperH) {
  impl_->analyzePattern(upperH);
  if (impl_->factor() == nullptr) throw std::runtime_error("SparseCholesky: CHOLMOD analysis failed");
  analyzed_ = true;
  ++analyzeCount_;
}

bool SparseCholesky::factorize(const SparseMatrix& upperH, double shift) {
  if (!analyzed_) throw std::logic_error("SparseCholesky::factorize before analyze");
  impl_->setShift(shift);
  impl_->factorize(upperH);
  ++factorizeCount_;
  return impl_->info() == Eigen::Success;
}

void SparseCholesky::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const { x = impl_->solve(b); }

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& b) const { return impl_->solve(b); }

double SparseCholesky::factorNonZeros() const { return impl_->common()->lnz; }
double SparseCholesky::factorFlops() const { return impl_->common()->fl; }
int SparseCholesky::selectedOrdering() const { return impl_->factor() ? impl_->factor()->ordering : -1; }

cholmod_factor_struct* SparseCholesky::cholmodFactor() const { return impl_->factor(); }
cholmod_common_struct* SparseCholesky::cholmodCommon() const { return impl_->common(); }

}  // namespace gss::graph
