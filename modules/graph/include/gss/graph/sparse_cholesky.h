#pragma once
/** @file sparse_cholesky.h
 *  Sparse Cholesky of the normal equations: CHOLMOD's supernodal LL^T through Eigen
 *  (Eigen::CholmodSupernodalLLT), with a configurable fill-reducing ordering. The symbolic
 *  analysis (ordering + elimination tree + supernodes) is done once per pattern and reused by
 *  every numeric factorisation. */
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>

struct cholmod_factor_struct;
struct cholmod_common_struct;

namespace gss::graph {

enum class Ordering {
  CholmodDefault,  ///< CHOLMOD's own choice (AMD, then METIS if AMD fills badly)
  Amd,
  Metis,
  Nesdis,  ///< CHOLMOD's nested dissection (METIS-based): ~5x faster on RTK-shaped graphs here
  Natural,
};
const char* orderingName(Ordering o);

class SparseCholesky {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  explicit SparseCholesky(Ordering ordering = Ordering::Nesdis);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /** Symbolic analysis of the pattern of `upperH` (upper triangle stored). */
  void analyze(const SparseMatrix& upperH);
  /** Numeric factorisation of H + shift I; false if not positive definite. */
  bool factorize(const SparseMatrix& upperH, double shift = 0.0);
  /** x = (H + shift I)^-1 b with the last factorisation. */
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;

  bool analyzed() const { return analyzed_; }
  int analyzeCount() const { return analyzeCount_; }
  int factorizeCount() const { return factorizeCount_; }
  /** Entries of L of the last factorisation (CHOLMOD's count), and the fill-in flops. */
  double factorNonZeros() const;
  double factorFlops() const;
  Ordering ordering() const { return ordering_; }
  /** The CHOLMOD ordering actually selected by the analysis (CHOLMOD_AMD, ...). */
  int selectedOrdering() const;

  /** Raw CHOLMOD access for Marginals (the factor of the last factorisation). */
  cholmod_factor_struct* cholmodFactor() const;
  cholmod_common_struct* cholmodCommon() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
  Ordering ordering_;
  bool analyzed_ = false;
  int analyzeCount_ = 0;
  int factorizeCount_ = 0;
};

}  // namespace gss::graph
