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
  const bool lm = options_.method == OptimizerOptions::Method::LevenbergMarquardt;

  auto t0 = Clock::now();
  double cost = assemble();
  const double firstAssemble_s = secondsSince(t0);
  report.initialCost = cost;
  if (!solver_.analyzed()) {
    t0 = Clock::now();
    if (givenOrdering_.empty())
      solver_.analyze(equations_.hessian());
    else
      solver_.analyze(equations_.hessian(), std::move(givenOrdering_));
    givenOrdering_.clear();
    report.analyze_s = secondsSince(t0);
  }

  const Eigen::VectorXd diag = equations_.hessian().diagonal();
  double lambda = lm ? options_.initialLambdaFactor * diag.maxCoeff() : 0.0;
  double nu = 2.0;
  double assemble_s = firstAssemble_s;
  bool polished = false;
  bool chordFactor = false;  // a factorisation of this solve is there to take a chord step with
  double factorLambda = lambda, lastStepMax = std::numeric_limits<double>::infinity();
  report.termination = "iteration limit";
  for (int it = 1; it <= options_.maxIterations; ++it) {
    const auto tIteration = Clock::now();
    IterationReport ir;
    ir.iteration = it;
    ir.assemble_s = assemble_s;
    bool accepted = false, stop = false;
    while (!accepted) {
      auto t = Clock::now();
      // Chord step: once the accepted steps are small, H barely moves between iterations (what
      // still changes is mostly the robust kernels' weights in g), so the last factor of this
      // solve serves again; a chord step that does not decrease the cost is retried with a fresh
      // factorisation, so it never counts as a rejection.
      const bool chord = lm && options_.chordStepMax > 0.0 && chordFactor && lastStepMax <= options_.chordStepMax;
      const bool ok = chord || factorize(lambda);
      if (!chord) factorLambda = lambda;
      chordFactor = ok;
      ir.factorize_s += secondsSince(t);
      if (!ok) {
        if (!lm) {
          report.termination = "H not positive definite";
          stop = true;
          break;
        }
        lambda = std::max(lambda, 1e-12) * nu;
        nu *= 2.0;
        if (++ir.rejectedSteps > options_.maxRejectedSteps) {
          report.termination = "factorisation failed repeatedly";
          stop = true;
          break;
        }
        continue;
      }
      t = Clock::now();
      rhs_ = -equations_.gradient();
      solver_.solve(rhs_, dx_);
      ir.solve_s += secondsSince(t);
      ir.stepNorm = dx_.norm();
      equations_.getState(x_);
      if (!dx_.allFinite()) {
        report.termination = "non-finite step";
        stop = true;
        break;
      }
      if (stepConverged(dx_, x_)) {
        report.converged = true;
        report.termination = "step below tolerance";
        stop = true;
        // This step is the polishing's first one but for the damping (negligible once no step was
        // rejected: lambda_0 is a tiny fraction of diag(H)), and below tolerance, so the polishing
        // would stop after it: take it as the polishing step, sparing an undamped factorisation.
        if (lm && ir.rejectedSteps == 0 && options_.polishingSteps > 0) {
          polished = true;
          takePolishingStep(report, cost);
        }
        break;
      }
      xBackup_ = x_;
      equations_.applyStep(dx_);
      // The cost at the new values comes with their normal equations: an accepted step (nearly
      // all of them from a Gauss-Newton start) needs those next, a rejected one re-assembles at
      // the restored values (one pass over the edges per accepted step instead of two).
      t = Clock::now();
      const double newCost = lm ? assemble() : equations_.graph().cost();
      const double stepAssemble_s = secondsSince(t);
      const double predicted = 0.5 * dx_.dot(factorLambda * dx_ + rhs_);
      const double gain = predicted > 0.0 ? (cost - newCost) / predicted : -1.0;
      if (!lm && !(newCost <= cost)) {
        // Gauss-Newton at the rounding floor of the cost (or diverging): keep the better state.
        equations_.setState(xBackup_);
        report.converged = std::isfinite(newCost) && newCost - cost <= 1e-6 * cost;
        report.termination = "cost stopped decreasing";
        stop = true;
        break;
      }
      if (!lm || (std::isfinite(newCost) && gain > 0.0)) {
        accepted = true;
        ir.lambda = factorLambda;
        lastStepMax = dx_.lpNorm<Eigen::Infinity>();
        if (lm && !chord) {
          lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
          nu = 2.0;
        }
        const double relativeDecrease = cost > 0.0 ? (cost - newCost) / cost : 0.0;
        if (lm) {
          cost = newCost;
          assemble_s = stepAssemble_s;
        } else {
          t = Clock::now();
          cost = assemble();
          assemble_s = secondsSince(t);
        }
        if (std::abs(relativeDecrease) < options_.relativeCostTolerance) {
          report.converged = true;
          report.termination = "relative cost decrease below tolerance";
          stop = true;
        }
      } else {
        equations_.setState(xBackup_);
        t = Clock::now();
        assemble();  // H, g at the restored values again (bitwise the previous assembly)
        ir.assemble_s += stepAssemble_s + secondsSince(t);
        chordFactor = false;  // the retry factorises (with more damping unless it was a chord step)
        if (predicted < options_.costRoundingFloor * cost) {
          // The model promised less than the cost can resolve: the gain ratio is rounding noise,
          // and more damping only repeats factorisations until the step is below tolerance.
          report.converged = true;
          report.termination = "predicted decrease below the cost's rounding floor";
          stop = true;
          break;
        }
        if (chord) continue;  // the old factor did not carry: a fresh one, no rejection
        lambda *= nu;
        nu *= 2.0;
        if (++ir.rejectedSteps > options_.maxRejectedSteps) {
          report.termination = "no cost decrease";
          report.converged = true;  // at a minimum to the damping's resolution
          stop = true;
          break;
        }
      }
    }
    ir.cost = cost;
    ir.total_s = secondsSince(tIteration);
    report.iterations.push_back(ir);
    if (stop) break;
  }
  if (lm && report.converged && !polished) polish(report);
  report.finalCost = assembledAtCurrentValues() ? assembledCost_ : equations_.graph().cost();
  report.analyzeCount = solver_.analyzeCount();
  return report;
}

void Optimizer::polish(OptimizationReport& report) {
  for (int i = 0; i < options_.polishingSteps; ++i) {
    IterationReport ir;
    // H is often already assembled here (the LM loop's last accepted step) and, after a rejected
    // polishing step, already factorised undamped: both are bitwise what a redo would give.
    auto t = Clock::now();
    const double cost = assembledAtCurrentValues() ? assembledCost_ : assemble();
    ir.assemble_s = secondsSince(t);
    t = Clock::now();
    const bool ok = undampedFactorIsCurrent_ || factorize(0.0);
    ir.factorize_s = secondsSince(t);
    if (!ok) return;  // singular without damping
    t = Clock::now();
    rhs_ = -equations_.gradient();
    solver_.solve(rhs_, dx_);
    ir.solve_s = secondsSince(t);
    equations_.getState(x_);
    if (!dx_.allFinite() || !takePolishingStep(report, cost, &ir)) return;
    if (stepConverged(dx_, x_)) return;
  }
}

bool Optimizer::takePolishingStep(OptimizationReport& report, double cost, IterationReport* timings) {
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
  IterationReport ir = timings ? *timings : IterationReport{};
  ir.iteration = static_cast<int>(report.iterations.size()) + 1;
  ir.cost = newCost;
  ir.stepNorm = dx_.norm();
  ir.rejectedSteps = 0;
  ir.lambda = 0.0;
  report.iterations.push_back(ir);
  return true;
}

Marginals Optimizer::marginals() {
  // After optimize() H is usually assembled and factorised undamped at the solution already.
  if (!assembledAtCurrentValues()) assemble();
  if (!solver_.analyzed()) solver_.analyze(equations_.hessian());
  if (!undampedFactorIsCurrent_ && !factorize(0.0))
    throw std::runtime_error("Optimizer::marginals: H is not positive definite (gauge not fixed?)");
  return Marginals(equations_, solver_);
}

bool Optimizer::replaceEdge(std::size_t index, std::unique_ptr<Edge> edge) {
  Graph& graph = equations_.graph();
  if (!edge || index >= graph.edges().size() || !equations_.transferSlots(*graph.edges()[index], *edge)) return false;
  graph.replaceEdge(index, std::move(edge));
  xAssembled_.resize(0);  // H and g no longer describe the edges
  undampedFactorIsCurrent_ = false;
  return true;
}

double Optimizer::assemble() {
  assembledCost_ = equations_.assemble();
  equations_.getState(xAssembled_);
  pinnedAtAssembly_ = equations_.pinnedVertices();
  undampedFactorIsCurrent_ = false;
  return assembledCost_;
}

bool Optimizer::factorize(double lambda) {
  const bool ok = solver_.factorize(equations_.hessian(), lambda);
  undampedFactorIsCurrent_ = ok && lambda == 0.0 && assembledAtCurrentValues();
  return ok;
}

bool Optimizer::assembledAtCurrentValues() {
  if (xAssembled_.size() != equations_.size() || equations_.pinnedVertices() != pinnedAtAssembly_) return false;
  equations_.getState(xCurrent_);
  return xCurrent_ == xAssembled_;
}

}  // namespace gss::graph
