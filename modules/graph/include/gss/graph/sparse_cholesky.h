#pragma once
/** @file sparse_cholesky.h
 *  Sparse Cholesky of the normal equations: CHOLMOD's LL^T through Eigen
 *  (Eigen::CholmodDecomposition), simplicial (default, see Factorization), supernodal, or chosen
 *  by the size of L (the Optimizer's default), with a
 *  configurable fill-reducing ordering. The symbolic analysis
 *  (ordering + elimination tree + supernodes) is done once per pattern and reused by every numeric
 *  factorisation; a later pattern of the same unknowns may reuse the ordering (analyze with a
 *  permutation), which skips the nested dissection. */
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>
#include <vector>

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
/** Name of a CHOLMOD ordering code (SparseCholesky::selectedOrdering(): "AMD", "NESDIS", ...). */
const char* cholmodOrderingName(int cholmodOrdering);

/** Numeric factorisation. Measured on RTK-shaped H (NESDIS, 2 shared cores, Debian's reference
 *  BLAS): bench_graph (60k unknowns, nnz(L) 2.5M, 107 Mflop) 0.107 s simplicial vs 0.149 s
 *  supernodal, and the selected inversion reads a simplicial factor in place (0.19 vs 0.43 s with
 *  the copy); the 841-epoch severe canyon (4k unknowns, 1.9 Mflop) 2.5 vs 9-16 ms (per-supernode
 *  and OpenMP overhead). CHOLMOD's own rule (Auto) picks supernodal from 40 flops per nnz(L). */
enum class Factorization {
  Simplicial,
  Supernodal,
  Auto,  ///< CHOLMOD's choice per analysis: supernodal when flops / nnz(L) >= 40
  /** Simplicial unless the analysis predicts nnz(L) >= SparseCholesky::supernodalMinFactorNonZeros:
   *  24 h of 1 Hz open sky (259k unknowns, nnz(L) 10.6M, 454 Mflop) factorises in 0.50 s
   *  supernodal vs 0.57 s simplicial, with one transposed copy of H instead of two and no growth of
   *  L during the factorisation (-70 MB peak RSS); at 1 h (nnz(L) 0.44M) both take 27-30 ms, and
   *  canyon-size graphs are 4x faster simplicial. CHOLMOD's Auto rule (flops / nnz(L)) sees no
   *  size: it gives 40.5 at 1 h and 43 at 24 h. */
  BySize,
};

/** The pattern of an upper-stored symmetric matrix in compressed columns (what an analysis reads). */
struct SparsePattern {
  int n = 0;
  const int* outer = nullptr;  ///< n + 1 column starts
  const int* inner = nullptr;  ///< row indices, ascending in every column
};

class SparseCholesky {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

  /** Factorization::BySize switches to supernodal from this many entries of L. */
  static constexpr double kSupernodalMinFactorNonZeros = 2e6;

  explicit SparseCholesky(Ordering ordering = Ordering::Nesdis, Factorization kind = Factorization::Simplicial,
                          double supernodalMinFactorNonZeros = kSupernodalMinFactorNonZeros);
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /** Symbolic analysis of the pattern of `upperH` (upper triangle stored). */
  void analyze(const SparseMatrix& upperH);
  /** The same with a given fill-reducing permutation (permutation[k] = unknown eliminated k-th, as
   *  permutation() returns; CHOLMOD postorders it): no ordering is computed. Throws
   *  std::invalid_argument unless it is a permutation of the unknowns. */
  void analyze(const SparseMatrix& upperH, std::vector<int> permutation);
  /** Both from the pattern alone (CHOLMOD reads no values in an analysis): the matrix's values
   *  need not exist yet. */
  void analyze(const SparsePattern& upper);
  void analyze(const SparsePattern& upper, std::vector<int> permutation);
  /** The fill-reducing permutation of the last analysis (empty before one). */
  std::vector<int> permutation() const;
  /** Numeric factorisation of H + shift I; false if not positive definite. */
  bool factorize(const SparseMatrix& upperH, double shift = 0.0);
  /** The same from `triangle`, the triangle of P H P^T (P = permutation()) that cholmod_factorize
   *  would copy H into on every call: the lower one for a supernodal factor, the upper one for a
   *  simplicial factor (permutedLower()), rows ascending in every column (what CHOLMOD's
   *  transposes give; the simplicial factorisation's order of operations depends on it). CHOLMOD's
   *  numeric routines are called on it directly (cholmod_super_numeric / cholmod_rowfac and the
   *  final conversion, as cholmod_factorize_p does after its copy): the same factor bit for bit,
   *  without the per-call copy of H (24 h of 1 Hz: 97 MB at the process's memory peak). */
  bool factorizePermuted(const SparseMatrix& triangle, double shift = 0.0);
  /** The triangle factorizePermuted() takes for the last analysis: lower (supernodal) or upper. */
  bool permutedLower() const { return supernodal(); }
  /** Frees the numeric values of the factor, keeping the analysis (the next factorize() allocates
   *  them again, as the first one did: the same factor). No solve until then. */
  void releaseFactor();
  /** x = (H + shift I)^-1 b with the last factorisation. */
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;

  bool analyzed() const { return analyzed_; }
  /** The last analysis made a supernodal factor (Supernodal, or Auto / BySize chose it). */
  bool supernodal() const;
  int analyzeCount() const { return analyzeCount_; }
  int factorizeCount() const { return factorizeCount_; }
  /** Entries of L of the last factorisation (CHOLMOD's count), and the fill-in flops. */
  double factorNonZeros() const;
  double factorFlops() const;
  Ordering ordering() const { return ordering_; }
  /** The CHOLMOD ordering actually selected by the analysis (CHOLMOD_AMD, ...; CHOLMOD_GIVEN after
   *  an analysis with a given permutation). */
  int selectedOrdering() const;
  /** The ordering the last analysis that computed one selected (a given permutation keeps it:
   *  the re-solves of a graph reuse their first ordering); -1 before any. */
  int computedOrdering() const { return computedOrdering_; }

  /** Raw CHOLMOD access for Marginals (the factor of the last factorisation). */
  cholmod_factor_struct* cholmodFactor() const;
  cholmod_common_struct* cholmodCommon() const;

 private:
  class Impl;
  /** BySize: the kind for the next analysis from nnz(H), and redoing an analysis of the wrong kind
   *  for its nnz(L) (same permutation). */
  void guessBySize(const SparsePattern& upper);
  void chooseBySize(const SparsePattern& upper);
  static SparsePattern patternOf(const SparseMatrix& upperH);

  std::unique_ptr<Impl> impl_;
  Ordering ordering_;
  Factorization kind_;
  double supernodalMinFactorNonZeros_;
  bool analyzed_ = false;
  int analyzeCount_ = 0;
  int factorizeCount_ = 0;
  int computedOrdering_ = -1;
};

}  // namespace gss::graph
