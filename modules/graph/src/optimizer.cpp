#include <gss/graph/optimizer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace gss::graph {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

Optimizer::Optimizer(Graph& graph, OptimizerOptions options)
    : options_(options), equations_(graph), solver_(options.ordering, options.factorization) {
  const int n = equations_.size();
  x_.resize(n);
  xBackup_.resize(n);
  dx_.resize(n);
  rhs_.resize(n);
}

bool Optimizer::stepConverged(const Eigen::VectorXd& dx, const Eigen::VectorXd& x) const {
  const double tol = options_.relativeStepTolerance;
  if (dx.norm() <= tol * (x.norm() + tol)) return true;
  return options_.absoluteStepTolerance > 0.0 && dx.lpNorm<Eigen::Infinity>() <= options_.absoluteStepTolerance;
}

// Levenberg-Marquardt after Nielsen (1999) / Madsen, Nielsen, Tingleff (2004):
//   (H + lambda I) dx = -g;  gain ratio rho = (F(x) - F(x + dx)) / (L(0) - L(dx)),
//   L(0) - L(dx) = 1/2 dx^T (lambda dx - g);
//   rho > 0: accept, lambda *= max(1/3, 1 - (2 rho - 1)^3), nu = 2;  else lambda *= nu, nu *= 2.
// Gauss-Newton is the same loop with lambda = 0 and every step accepted.
OptimizationReport Optimizer::optimize() {
  OptimizationReport report;
  report.unknowns = equations_.size();
  const Work before = work_;
  LmState st;
  st.lm = options_.method == OptimizerOptions::Method::LevenbergMarquardt;
  st.cost = startSolve(report);
  st.lambda = st.lm ? options_.initialLambdaFactor * equations_.hessian().diagonal().maxCoeff() : 0.0;
  st.factorLambda = st.lambda;
  st.exactStepMax = options_.exactCurvatureStepMax;
  report.termination = "iteration limit";
  for (int it = 1; it <= options_.maxIterations; ++it) {
    IterationReport ir;
    ir.iteration = it;
    StepOutcome outcome = StepOutcome::Retry;
    while (outcome == StepOutcome::Retry) {
      outcome = solveDampedSystem(st, ir, report);
      if (outcome == StepOutcome::Accepted) outcome = evaluateStep(st, ir, report);
    }
    ir.cost = st.cost;
    report.iterations.push_back(ir);
    if (outcome == StepOutcome::Stop) break;
  }
  if (st.lm && report.converged && !st.polished) polish(report);
  report.finalCost = assembledAtCurrentValues() ? assembledCost_ : equations_.graph().cost();
  report.analyzeCount = solver_.analyzeCount();
  report.assemblies = work_.assemblies - before.assemblies;
  report.factorizations = work_.factorizations - before.factorizations;
  report.assemble_s = work_.assemble_s - before.assemble_s;
  report.factorize_s = work_.factorize_s - before.factorize_s;
  report.solve_s = work_.solve_s - before.solve_s;
  return report;
}

double Optimizer::startSolve(OptimizationReport& report) {
  // The analysis first: it reads H's pattern only, and H's values come after it (its peak, the
  // nested dissection's copies of the pattern, meets no value array).
  if (!solver_.analyzed()) {
    const auto ta = Clock::now();
    analyze();
    report.analyze_s = secondsSince(ta);
  }
  const double cost = assemble();
  report.initialCost = cost;
  return cost;
}

void Optimizer::analyze() {
  if (givenOrdering_.empty())
    solver_.analyze(equations_.pattern());
  else
    solver_.analyze(equations_.pattern(), std::move(givenOrdering_));
  givenOrdering_.clear();
  // H in the factor's order from now on: no copy of it in every factorisation.
  equations_.permute(solver_.permutation(), solver_.permutedLower());
}

Optimizer::StepOutcome Optimizer::solveDampedSystem(LmState& st, IterationReport& ir, OptimizationReport& report) {
  // Chord step: once the accepted steps are small, H barely moves between iterations (what still
  // changes is mostly the robust kernels' weights in g), so the last factor of this solve serves
  // again; a chord step that does not decrease the cost is retried with a fresh factorisation, so
  // it never counts as a rejection.
  st.chord = st.lm && options_.chordStepMax > 0.0 && st.chordFactor && st.lastStepMax <= options_.chordStepMax;
  const bool ok = st.chord || factorize(st.lambda);
  if (!st.chord) {
    st.factorLambda = st.lambda;
    st.exact = equations_.curvatureCorrectedEdges() > 0;
  }
  st.chordFactor = ok;
  if (!ok) {
    if (!st.lm) return stop(report, false, "H not positive definite");
    st.lambda = std::max(st.lambda, 1e-12) * st.nu;
    st.nu *= 2.0;
    if (++ir.rejectedSteps > options_.maxRejectedSteps) return stop(report, false, "factorisation failed repeatedly");
    return StepOutcome::Retry;
  }
  rhs_ = -equations_.gradient();
  solveStep();
  ir.stepNorm = dx_.norm();
  ir.stepMax = dx_.lpNorm<Eigen::Infinity>();
  equations_.getState(x_);
  if (!dx_.allFinite()) return stop(report, false, "non-finite step");
  if (stepConverged(dx_, x_)) {
    // Below the resolution asked for (convergedStepMax) as well: x is the solution to it and H is
    // assembled there, so the step is not taken (taking it costs an assembly to confirm a change of
    // ~1e-9 m: 1 h open sky, both solves).
    if (st.lm && options_.convergedStepMax > 0.0 && ir.stepMax <= options_.convergedStepMax) {
      st.polished = true;
      return stop(report, true, "step below tolerance");
    }
    // This step is the polishing's first one but for the damping (negligible once no step was
    // rejected: lambda_0 is a tiny fraction of diag(H)), and below tolerance, so the polishing
    // would stop after it: take it as the polishing step, sparing an undamped factorisation.
    if (st.lm && ir.rejectedSteps == 0 && options_.polishingSteps > 0) {
      st.polished = true;
      takePolishingStep(report, st.cost);
    }
    return stop(report, true, "step below tolerance");
  }
  return StepOutcome::Accepted;  // a step to evaluate
}

Optimizer::StepOutcome Optimizer::evaluateStep(LmState& st, IterationReport& ir, OptimizationReport& report) {
  xBackup_ = x_;
  const double stepMax = ir.stepMax;  // of this dx_ (solveDampedSystem)
  equations_.applyStep(dx_);
  // The cost at the new values comes with their normal equations: an accepted step (nearly all of
  // them from a Gauss-Newton start) needs those next, a rejected one re-assembles at the restored
  // values (one pass over the edges per accepted step instead of two). Their H in the form the
  // next step takes if this one is accepted; a step that ends the solve (convergedStepMax) has no
  // next one, and the IRLS H is what marginals() factorises next (no second assembly for it).
  const bool exactNext = st.lm && stepMax <= st.exactStepMax && stepMax > options_.convergedStepMax;
  const double newCost = st.lm ? assemble(exactNext) : equations_.graph().cost();
  const double predicted = 0.5 * dx_.dot(st.factorLambda * dx_ + rhs_);
  const double gain = predicted > 0.0 ? (st.cost - newCost) / predicted : -1.0;
  if (!st.lm && !(newCost <= st.cost)) {
    // Gauss-Newton at the rounding floor of the cost (or diverging): keep the better state.
    equations_.setState(xBackup_);
    return stop(report, std::isfinite(newCost) && newCost - st.cost <= 1e-6 * st.cost, "cost stopped decreasing");
  }
  if (!st.lm || (std::isfinite(newCost) && gain > 0.0)) {
    ir.lambda = st.factorLambda;
    st.lastStepMax = stepMax;
    if (st.lm && !st.chord) {
      st.lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
      st.nu = 2.0;
    }
    const double relativeDecrease = st.cost > 0.0 ? (st.cost - newCost) / st.cost : 0.0;
    st.cost = st.lm ? newCost : assemble();
    if (st.lm && stepMax <= options_.convergedStepMax) {
      st.polished = true;  // below the resolution asked for: nothing left to polish
      return stop(report, true, "accepted step below the converged step");
    }
    if (std::abs(relativeDecrease) < options_.relativeCostTolerance)
      return stop(report, true, "relative cost decrease below tolerance");
    return StepOutcome::Accepted;
  }
  equations_.setState(xBackup_);
  // H, g at the restored values again: the IRLS H (bitwise the previous assembly unless the step
  // came from the exact curvature, whose retry takes the IRLS H).
  assemble();
  st.chordFactor = false;  // the retry factorises (with more damping unless it was a chord step)
  // The model promised less than the cost can resolve: the gain ratio is rounding noise, and more
  // damping only repeats factorisations until the step is below tolerance.
  if (predicted < options_.costRoundingFloor * st.cost) return stop(report, true, "predicted decrease below the cost's rounding floor");
  if (st.chord) return StepOutcome::Retry;  // the old factor did not carry: a fresh one, no rejection
  if (st.exact) {  // the exact model did not carry: the IRLS one, no rejection
    st.exactStepMax *= 0.1;
    return StepOutcome::Retry;
  }
  st.lambda *= st.nu;
  st.nu *= 2.0;
  if (++ir.rejectedSteps > options_.maxRejectedSteps) return stop(report, true, "no cost decrease");  // at a minimum to the damping's resolution
  return StepOutcome::Retry;
}

Optimizer::StepOutcome Optimizer::stop(OptimizationReport& report, bool converged, const char* why) {
  report.converged = converged;
  report.termination = why;
  return StepOutcome::Stop;
}

void Optimizer::polish(OptimizationReport& report) {
  for (int i = 0; i < options_.polishingSteps; ++i) {
    // H is often already assembled here (the LM loop's last accepted step) and, after a rejected
    // polishing step, already factorised undamped: both are bitwise what a redo would give.
    const double cost = assembledAtCurrentValues() ? assembledCost_ : assemble();
    if (!(undampedFactorIsCurrent_ || factorize(0.0))) return;  // singular without damping
    rhs_ = -equations_.gradient();
    solveStep();
    equations_.getState(x_);
    if (!dx_.allFinite() || !takePolishingStep(report, cost)) return;
    if (stepConverged(dx_, x_)) return;
  }
}

bool Optimizer::takePolishingStep(OptimizationReport& report, double cost) {
  xBackup_ = x_;
  equations_.applyStep(dx_);
  // Assembled with its cost: the marginals (or a further polishing step) then find H current.
  const double newCost = assemble();
  // Rounding floor of the cost: r_w carries ~1e-14 m / sigma of noise per residual, so
  // F = 1/2 sum r_w^2 is only known to ~1e-10 relative (measured on the small test graph).
  if (!(newCost <= cost * (1.0 + 1e-9))) {
    equations_.setState(xBackup_);
    return false;
  }
  IterationReport ir;
  ir.iteration = static_cast<int>(report.iterations.size()) + 1;
  ir.cost = newCost;
  ir.stepNorm = dx_.norm();
  ir.stepMax = dx_.lpNorm<Eigen::Infinity>();
  ir.rejectedSteps = 0;
  ir.lambda = 0.0;
  report.iterations.push_back(ir);
  return true;
}

Marginals Optimizer::marginals() {
  // After optimize() H is usually assembled and factorised undamped at the solution already.
  if (!solver_.analyzed()) analyze();
  // H with the exact robust curvature differs from the IRLS one where a Huber edge is beyond its
  // threshold: the covariance is the IRLS H's (as without it), so assembled again in that form.
  if (!assembledAtCurrentValues() || equations_.curvatureCorrectedEdges() > 0) assemble();
  if (!undampedFactorIsCurrent_ && !factorize(0.0))
    throw std::runtime_error("Optimizer::marginals: H is not positive definite (gauge not fixed?)");
  return Marginals(equations_, solver_);
}

void Optimizer::releaseFactor() {
  solver_.releaseFactor();
  undampedFactorIsCurrent_ = false;
}

bool Optimizer::replaceEdge(std::size_t index, std::unique_ptr<Edge> edge) {
  Graph& graph = equations_.graph();
  if (!edge || index >= graph.edges().size() || !equations_.transferSlots(index, *edge)) return false;
  graph.replaceEdge(index, std::move(edge));
  xAssembled_.resize(0);  // H and g no longer describe the edges
  undampedFactorIsCurrent_ = false;
  return true;
}

void Optimizer::solveStep() {
  const auto t = Clock::now();
  solver_.solve(rhs_, dx_);
  work_.solve_s += secondsSince(t);
}

double Optimizer::assemble(bool exact) {
  const auto t = Clock::now();
  equations_.setExactRobustCurvature(exact);
  assembledCost_ = equations_.assemble();
  ++work_.assemblies;
  work_.assemble_s += secondsSince(t);
  equations_.getState(xAssembled_);
  pinnedAtAssembly_ = equations_.pinnedVertices();
  undampedFactorIsCurrent_ = false;
  return assembledCost_;
}

bool Optimizer::factorize(double lambda) {
  const auto t = Clock::now();
  const bool ok = equations_.permuted() ? solver_.factorizePermuted(equations_.hessian(), lambda)
                                         : solver_.factorize(equations_.hessian(), lambda);
  undampedFactorIsCurrent_ = ok && lambda == 0.0 && assembledAtCurrentValues();
  ++work_.factorizations;
  work_.factorize_s += secondsSince(t);
  return ok;
}

bool Optimizer::assembledAtCurrentValues() {
  if (xAssembled_.size() != equations_.size() || equations_.pinnedVertices() != pinnedAtAssembly_) return false;
  equations_.getState(xCurrent_);
  return xCurrent_ == xAssembled_;
}

}  // namespace gss::graph
