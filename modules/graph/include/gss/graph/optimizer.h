#pragma once
/** @file optimizer.h
 *  Sparse nonlinear least squares on a Graph: Levenberg-Marquardt with Nielsen's damping update,
 *  or plain Gauss-Newton. Each iteration: assemble H, g (values only, pattern fixed), factorize
 *  H + lambda I with CHOLMOD (symbolic analysis done once), solve (H + lambda I) dx = -g. */
#include <gss/graph/graph.h>
#include <gss/graph/marginals.h>
#include <gss/graph/normal_equations.h>
#include <gss/graph/sparse_cholesky.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace gss::graph {

struct OptimizerOptions {
  enum class Method { LevenbergMarquardt, GaussNewton };
  Method method = Method::LevenbergMarquardt;
  Ordering ordering = Ordering::Nesdis;
  Factorization factorization = Factorization::BySize;
  int maxIterations = 50;
  /** Stop when (F_old - F_new) / F_old < this after an accepted step. The cost of ECEF-scale
   *  ranges has a rounding floor near 1e-9 m / sigma per residual, so do not ask for much less. */
  double relativeCostTolerance = 1e-10;
  /** Stop when |dx| <= tol (|x| + tol) (Nielsen's step criterion). */
  double relativeStepTolerance = 1e-14;
  /** Stop when max |dx_i| <= this (0 disables); e.g. 1e-6 m for ECEF positions, where |x| is huge. */
  double absoluteStepTolerance = 0.0;
  /** LM: an accepted step with max |dx_i| <= this ends the iterations as converged, without
   *  polishing (0 disables): the next step would be smaller still (by the convergence rate: ~0.6
   *  per iteration for IRLS, far less for Newton), e.g. 1e-4 m below an output's 0.1 mm
   *  resolution. Spares the step that would only confirm it (a solve, an assembly, often a
   *  factorisation). */
  double convergedStepMax = 0.0;
  /** LM: lambda_0 = tau * max diag(H). */
  double initialLambdaFactor = 1e-6;
  /** LM: a rejected step whose predicted decrease L(0) - L(dx) is below this x F ends the
   *  iterations as converged. The cost of ECEF-scale ranges carries rounding noise of about
   *  sqrt(2F) x 1e-6 (whitened residuals of ~2e7 m ranges at mm sigmas), 1e-9-1e-8 x F on RTK
   *  graphs (measured: a 1 h 10 Hz graph at F = 2.4e4 rose by 4e-5..3e-4 on steps predicted to
   *  lower it by 2.6e-5); below that the gain ratio is noise and each further rejection is a
   *  wasted factorisation. 0 disables. */
  double costRoundingFloor = 1e-8;
  /** LM: consecutive rejected steps before giving up. */
  int maxRejectedSteps = 20;
  /** LM: undamped polishing steps after convergence, accepted while the cost stays within its
   *  rounding floor (1e-9 relative). Near the minimum the LM gain ratio is blind below that
   *  floor (steps of ~1e-8 m change the cost by ~1e-12, its noise is ~1e-10); the quadratic
   *  model is not. */
  int polishingSteps = 2;
  /** LM: after an accepted step with max |dx_i| <= this, the next step reuses the last factor of
   *  H + lambda I (a chord step: assembly and triangular solves, no factorisation) while it
   *  decreases the cost; 0 disables. Near the minimum the iterations are paced by the robust
   *  kernels' weights, not by H. */
  double chordStepMax = 0.0;
  /** LM: after an accepted step with max |dx_i| <= this, H takes the exact curvature of the Huber
   *  edges beyond their threshold (NormalEquations::setExactRobustCurvature); 0 disables. Same
   *  minimum; near it Newton converges in a step or two where IRLS creeps (24 h of 1 Hz: 8
   *  iterations at a rate of ~0.6). Far from it the Huber edges' set is not yet the minimum's and
   *  the exact model overshoots (24 h from the filter's start: 30 iterations): hence the step
   *  bound, and an exact step that fails is retried with the IRLS H at the same damping, the bound
   *  cut tenfold for the rest of the solve (the simulated severe canyon: every exact step failed,
   *  each a wasted factorisation). */
  double exactCurvatureStepMax = 0.0;
};

struct IterationReport {
  int iteration = 0;
  double cost = 0.0;        ///< after the iteration
  double stepNorm = 0.0;    ///< |dx| of the accepted (or last tried) step
  double stepMax = 0.0;     ///< max |dx_i| of that step
  double lambda = 0.0;      ///< damping used for the accepted step (0 for Gauss-Newton)
  int rejectedSteps = 0;
};

struct OptimizationReport {
  double initialCost = 0.0, finalCost = 0.0;
  bool converged = false;
  std::string termination;
  int unknowns = 0;
  double analyze_s = 0.0;
  int analyzeCount = 0;
  std::vector<IterationReport> iterations;
  /** The work of this optimize() call, all of it (the confirming assembly of the last step too):
   *  passes over the edges, numeric factorisations, triangular solves, and their times (one
   *  account, Optimizer's running totals; the iterations keep costs and steps only). */
  int assemblies = 0, factorizations = 0;
  double assemble_s = 0.0, factorize_s = 0.0, solve_s = 0.0;
};

class Optimizer {
 public:
  /** Freezes the graph's structure: numbers the unknowns and builds the pattern of H. */
  Optimizer(Graph& graph, OptimizerOptions options = {});

  OptimizationReport optimize();
  /** The fill-reducing permutation for the symbolic analysis (instead of computing `ordering`),
   *  e.g. a previous graph's (SparseCholesky::permutation) mapped to this graph's unknowns: a
   *  re-solve after small changes then skips the nested dissection. Call before optimize(). */
  void useOrdering(std::vector<int> permutation) { givenOrdering_ = std::move(permutation); }
  /** Puts `edge` in place of graph edge `index` without rebuilding H's pattern (its vertices must be
   *  among the old edge's: a subset keeps the pattern valid, with explicit zeros where blocks
   *  vanished); false, changing nothing, otherwise. The next optimize() reuses the analysis. */
  bool replaceEdge(std::size_t index, std::unique_ptr<Edge> edge);
  /** Marginal covariances at the current values (re-linearises and factorizes H, no damping; the
   *  IRLS H, w J^T J, with or without exactCurvatureStepMax). */
  Marginals marginals();
  /** Frees the factor's numeric values (keeping the symbolic analysis) until the next
   *  factorisation, e.g. while the caller works between solves that will factorise again anyway
   *  (24 h of 1 Hz: nnz(L) 10.6M, 112 MB). A later marginals() factorises again. */
  void releaseFactor();

  const NormalEquations& normalEquations() const { return equations_; }
  const SparseCholesky& solver() const { return solver_; }

 private:
  /** The damping and step bookkeeping of one optimize() call. */
  struct LmState {
    bool lm = true;
    double cost = 0.0, lambda = 0.0, nu = 2.0;
    double factorLambda = 0.0;  ///< damping of the factor the step was solved with
    double lastStepMax = std::numeric_limits<double>::infinity();  ///< max |dx_i| of the last accepted step
    bool chordFactor = false;   ///< a factorisation of this solve is there to take a chord step with
    bool chord = false;         ///< the current step is a chord step
    bool exact = false;         ///< the factor the step was solved with is of H with the exact robust curvature
    double exactStepMax = 0.0;  ///< exactCurvatureStepMax, cut by the exact steps that failed
    bool polished = false;
  };
  /** Accepted: a step to evaluate (from solveDampedSystem) or taken (from evaluateStep); Retry:
   *  solve again with the damping raised or a fresh factor; Stop: report.termination says why. */
  enum class StepOutcome { Accepted, Retry, Stop };
  /** Analyses H's pattern (once per optimiser), then assembles H, g at the start values; returns the cost. */
  double startSolve(OptimizationReport& report);
  /** Factorises H + lambda I (or reuses the factor: chord step) and solves for dx_. */
  StepOutcome solveDampedSystem(LmState& st, IterationReport& ir, OptimizationReport& report);
  /** Applies dx_ and accepts it by the gain ratio (LM) or the cost (GN), or undoes it. */
  StepOutcome evaluateStep(LmState& st, IterationReport& ir, OptimizationReport& report);
  static StepOutcome stop(OptimizationReport& report, bool converged, const char* why);
  bool stepConverged(const Eigen::VectorXd& dx, const Eigen::VectorXd& x) const;
  void polish(OptimizationReport& report);
  /** Applies dx_ (x_ = the values before it) as a polishing step: kept, and recorded in `report`
   *  with `timings`, when the cost stays within its rounding floor of `cost`; else undone. */
  bool takePolishingStep(OptimizationReport& report, double cost);
  /** Symbolic analysis of H (the given ordering, else the solver's own), then H laid out in the
   *  factor's order (NormalEquations::permute). */
  void analyze();
  /** Assembles H, g at the current values and remembers those values (xAssembled_); `exact`:
   *  with the exact robust curvature. */
  double assemble(bool exact = false);
  /** Factorises H + lambda I; tracks whether the factor is of the undamped H at the current values. */
  bool factorize(double lambda);
  /** H, g were assembled at exactly the current vertex values and pins (nothing changed since). */
  bool assembledAtCurrentValues();

  OptimizerOptions options_;
  NormalEquations equations_;
  SparseCholesky solver_;
  Eigen::VectorXd x_, xBackup_, dx_, rhs_;
  Eigen::VectorXd xAssembled_, xCurrent_;
  std::vector<int> givenOrdering_;
  double assembledCost_ = 0.0;
  int pinnedAtAssembly_ = 0;  ///< vertices pinned (fixed after the pattern) when H was assembled
  bool undampedFactorIsCurrent_ = false;
  /** Running totals of the work (OptimizationReport takes the difference over one optimize()). */
  struct Work {
    int assemblies = 0, factorizations = 0;
    double assemble_s = 0.0, factorize_s = 0.0, solve_s = 0.0;
  } work_;
  /** solver_.solve(rhs_, dx_), timed into work_. */
  void solveStep();
};

}  // namespace gss::graph
