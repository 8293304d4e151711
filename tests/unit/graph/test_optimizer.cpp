// The sparse LM/GN optimiser against a dense solver, on gauge-free and robust problems, and the
// once-only symbolic analysis.
#include "rtk_shaped_problem.h"
#include "small_problem.h"

#include <gss/graph/optimizer.h>

#include <cholmod.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

using namespace gss::graph;
using gss::graph::test_support::makeSmallProblem;

namespace {
Eigen::VectorXd stateOf(const NormalEquations& ne) {
  Eigen::VectorXd x;
  ne.getState(x);
  return x;
}
}  // namespace

TEST(GraphOptimizer, AssembledHessianEqualsDenseJtJ) {
  auto p = makeSmallProblem();
  NormalEquations ne(p->graph);
  ne.assemble();
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  test_support::denseLinearSystem(p->graph, a, b);
  const Eigen::MatrixXd dense = a.transpose() * a;
  const NormalEquations::SparseMatrix full = ne.hessian().selfadjointView<Eigen::Upper>();
  const Eigen::MatrixXd sparse(full);
  EXPECT_LT((sparse - dense).norm(), 1e-12 * dense.norm());
  EXPECT_LT((ne.gradient() - a.transpose() * b).norm(), 1e-12 * (a.transpose() * b).norm());
}

TEST(GraphOptimizer, SameSolutionAsDenseGaussNewton) {
  for (auto method : {OptimizerOptions::Method::LevenbergMarquardt, OptimizerOptions::Method::GaussNewton}) {
    for (auto ordering : {Ordering::Amd, Ordering::Nesdis, Ordering::Metis, Ordering::CholmodDefault}) {
      auto sparseProblem = makeSmallProblem();
      auto denseProblem = makeSmallProblem();
      OptimizerOptions o;
      o.method = method;
      o.ordering = ordering;
      o.relativeCostTolerance = 1e-15;  // run to the floor: the default 1e-10 stops ~1e-8 m early
      Optimizer opt(sparseProblem->graph, o);
      const OptimizationReport rep = opt.optimize();
      EXPECT_TRUE(rep.converged) << rep.termination;
      const Eigen::VectorXd reference = test_support::denseGaussNewton(denseProblem->graph);
      EXPECT_LT((stateOf(opt.normalEquations()) - reference).lpNorm<Eigen::Infinity>(), 1e-9)
          << orderingName(ordering) << (method == OptimizerOptions::Method::GaussNewton ? " GN" : " LM");
    }
  }
}

TEST(GraphOptimizer, GroupEdgeIsIndependentOfTheReferenceSatellite) {
  // The full DD covariance makes the solution invariant to the reference choice (it would not be
  // with per-DD diagonal weights).
  auto a = makeSmallProblem(0), b = makeSmallProblem(3);
  Optimizer oa(a->graph), ob(b->graph);
  oa.optimize();
  ob.optimize();
  EXPECT_LT((stateOf(oa.normalEquations()) - stateOf(ob.normalEquations())).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_NEAR(a->graph.cost(), b->graph.cost(), 1e-9 * a->graph.cost());
}

TEST(GraphOptimizer, SymbolicAnalysisDoneOnce) {
  auto p = makeSmallProblem();
  Optimizer opt(p->graph);
  const OptimizationReport rep = opt.optimize();
  ASSERT_GE(rep.iterations.size(), 3u);  // a nonlinear start: several factorizations
  EXPECT_EQ(opt.solver().analyzeCount(), 1);
  EXPECT_GE(opt.solver().factorizeCount(), static_cast<int>(rep.iterations.size()));
  opt.marginals();
  opt.optimize();  // a second run on the same structure reuses it too
  EXPECT_EQ(opt.solver().analyzeCount(), 1);
  for (size_t i = 1; i < rep.iterations.size(); ++i)
    EXPECT_LE(rep.iterations[i].cost, rep.iterations[i - 1].cost * (1 + 1e-9));  // never up (beyond the rounding floor)
}

TEST(GraphOptimizer, GaugeFixedByOneVertexConvergesFromPerturbedStart) {
  Graph g;
  std::vector<PositionVertex*> x;
  std::vector<Eigen::Vector3d> truth;
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 5.0);
  for (int k = 0; k < 30; ++k) {
    truth.emplace_back(10.0 * k, std::sin(0.3 * k), 0.1 * k * k);
    x.push_back(g.addVertex<PositionVertex>(truth.back() + Eigen::Vector3d(n(rng), n(rng), n(rng))));
  }
  x[0]->setValue(truth[0]);
  x[0]->setFixed(true);  // gauge: relative edges leave a 3-D translation free
  for (int k = 1; k < 30; ++k) {
    g.addEdge<PositionDifferenceEdge>(x[k - 1], x[k], truth[k] - truth[k - 1], NoiseModel::isotropic(3, 0.01));
    if (k >= 2) g.addEdge<PositionDifferenceEdge>(x[k - 2], x[k], truth[k] - truth[k - 2], NoiseModel::diagonal(Eigen::Vector3d(0.02, 0.02, 0.05)));
  }
  Optimizer opt(g);
  const OptimizationReport rep = opt.optimize();
  EXPECT_TRUE(rep.converged) << rep.termination;
  EXPECT_GT(rep.initialCost, 1e5);
  EXPECT_LT(rep.finalCost, 1e-16);
  for (int k = 0; k < 30; ++k) EXPECT_LT((x[k]->value() - truth[k]).norm(), 1e-9);
  // Without the fixed vertex H is singular: Gauss-Newton reports it instead of returning garbage.
  x[0]->setFixed(false);
  OptimizerOptions gn;
  gn.method = OptimizerOptions::Method::GaussNewton;
  Optimizer singular(g, gn);
  const OptimizationReport bad = singular.optimize();
  EXPECT_FALSE(bad.converged) << bad.termination;
  EXPECT_EQ(bad.termination, "H not positive definite");
}

TEST(GraphOptimizer, RobustKernelFormulas) {
  // Hand values: Huber k=2 at s=16 (|r|=4): rho = 2*2*4 - 4 = 12, w = 2/4.
  EXPECT_DOUBLE_EQ(RobustKernel::huber(2).rho(16), 12.0);
  EXPECT_DOUBLE_EQ(RobustKernel::huber(2).weight(16), 0.5);
  EXPECT_DOUBLE_EQ(RobustKernel::huber(2).weight(3), 1.0);
  // Cauchy c=1 at s=3: rho = ln 4, w = 1/4. DCS phi=1 at s=3: rho = (9-1)/4 = 2, w = (2/4)^2.
  EXPECT_DOUBLE_EQ(RobustKernel::cauchy(1).rho(3), std::log(4.0));
  EXPECT_DOUBLE_EQ(RobustKernel::cauchy(1).weight(3), 0.25);
  EXPECT_DOUBLE_EQ(RobustKernel::dcs(1).rho(3), 2.0);
  EXPECT_DOUBLE_EQ(RobustKernel::dcs(1).weight(3), 0.25);
  // The weight is rho'(s) (IRLS) for every kernel, checked numerically on both sides of the knee.
  for (const RobustKernel& k : {RobustKernel::none(), RobustKernel::huber(1.5), RobustKernel::cauchy(2.0), RobustKernel::dcs(4.0)})
    for (double s : {0.3, 1.0, 2.0, 5.0, 30.0, 400.0}) {
      const double h = 1e-5 * s;
      EXPECT_NEAR(k.weight(s), (k.rho(s + h) - k.rho(s - h)) / (2 * h), 1e-6) << static_cast<int>(k.type()) << " s=" << s;
    }
}

TEST(GraphOptimizer, RobustKernelsDownWeightAnOutlier) {
  const Eigen::Vector3d truth(1.0, 2.0, 3.0);
  for (const RobustKernel& kernel : {RobustKernel::huber(1.345), RobustKernel::cauchy(2.0), RobustKernel::dcs(4.0)}) {
    Graph g;
    auto* x = g.addVertex<PositionVertex>(Eigen::Vector3d::Zero());
    std::vector<PositionPriorEdge*> edges;
    const double offsets[] = {0.3, -0.2, 0.1, -0.4, 0.25, -0.15, 0.05, -0.05, 0.2};
    for (double d : offsets)
      edges.push_back(g.addEdge<PositionPriorEdge>(x, truth + Eigen::Vector3d(d, -d, 0.5 * d), NoiseModel::isotropic(3, 0.3), kernel));
    auto* outlier = g.addEdge<PositionPriorEdge>(x, truth + Eigen::Vector3d(20, 0, 0), NoiseModel::isotropic(3, 0.3), kernel);
    Optimizer opt(g);
    opt.optimize();
    // Least squares would be pulled 2 m in x; the robust estimate stays with the inliers.
    EXPECT_LT((x->value() - truth).norm(), 0.15) << static_cast<int>(kernel.type());
    outlier->linearize();
    const double s = outlier->squaredWhitenedNorm();
    EXPECT_DOUBLE_EQ(outlier->irlsWeight(), kernel.weight(s));
    EXPECT_LT(outlier->irlsWeight(), 0.1);
    for (auto* e : edges) {
      e->linearize();
      EXPECT_DOUBLE_EQ(e->irlsWeight(), kernel.weight(e->squaredWhitenedNorm()));
      EXPECT_GT(e->irlsWeight(), 4.0 * outlier->irlsWeight());
    }
  }
}

TEST(GraphOptimizer, ChordStepsReachTheSameMinimumWithFewerFactorisations) {
  // Huber priors with an outlier: after the first step only the IRLS weights move (g, not H much),
  // which chord steps (the last factor reused) follow as well as fresh factorisations do.
  auto solve = [](double chordStepMax, Eigen::Vector3d& x, int& factorizations) {
    const Eigen::Vector3d truth(1.0, 2.0, 3.0);
    Graph g;
    auto* v = g.addVertex<PositionVertex>(Eigen::Vector3d::Zero());
    for (double d : {0.3, -0.2, 0.1, -0.4, 0.25, -0.15, 0.05, -0.05, 0.2})
      g.addEdge<PositionPriorEdge>(v, truth + Eigen::Vector3d(d, -d, 0.5 * d), NoiseModel::isotropic(3, 0.3), RobustKernel::huber(1.345));
    g.addEdge<PositionPriorEdge>(v, truth + Eigen::Vector3d(20, 0, 0), NoiseModel::isotropic(3, 0.3), RobustKernel::huber(1.345));
    OptimizerOptions o;
    o.chordStepMax = chordStepMax;
    o.absoluteStepTolerance = 1e-12;
    Optimizer opt(g, o);
    const OptimizationReport rep = opt.optimize();
    EXPECT_TRUE(rep.converged) << rep.termination;
    x = v->value();
    factorizations = opt.solver().factorizeCount();
  };
  Eigen::Vector3d plain, chord;
  int plainCount = 0, chordCount = 0;
  solve(0.0, plain, plainCount);
  solve(1e3, chord, chordCount);
  EXPECT_LT((plain - chord).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LT(chordCount, plainCount);
}

TEST(GraphOptimizer, ExactHuberCurvatureReachesTheSameMinimumInFewerFactorisations) {
  // Huber priors most of which lie beyond their threshold at the minimum: IRLS converges linearly
  // there (the weights chase the residuals), Newton with their exact curvature in a few steps. Same
  // minimum, and the marginals are those of the IRLS H either way.
  auto solve = [](double exactStepMax, Eigen::Vector3d& x, Eigen::MatrixXd& cov, int& factorizations) {
    const Eigen::Vector3d truth(1.0, 2.0, 3.0);
    Graph g;
    auto* v = g.addVertex<PositionVertex>(Eigen::Vector3d::Zero());
    for (double d : {-3.0, -2.0, -1.2, -0.6, 0.1, 0.7, 1.5, 2.5, 4.0})
      g.addEdge<PositionPriorEdge>(v, truth + Eigen::Vector3d(d, -0.5 * d, 0.3 * d * d), NoiseModel::isotropic(3, 0.3),
                                   RobustKernel::huber(1.345));
    g.addEdge<PositionPriorEdge>(v, truth, NoiseModel::isotropic(3, 3.0));
    OptimizerOptions o;
    o.exactCurvatureStepMax = exactStepMax;
    o.absoluteStepTolerance = 1e-12;
    o.relativeCostTolerance = 1e-15;  // IRLS creeps: run both to the floor
    Optimizer opt(g, o);
    const OptimizationReport rep = opt.optimize();
    EXPECT_TRUE(rep.converged) << rep.termination;
    x = v->value();
    cov = opt.marginals().covariance(*v);
    factorizations = rep.factorizations;
  };
  Eigen::Vector3d irls, exact;
  Eigen::MatrixXd irlsCov, exactCov;
  int irlsCount = 0, exactCount = 0;
  solve(0.0, irls, irlsCov, irlsCount);
  solve(1e3, exact, exactCov, exactCount);
  EXPECT_LT((irls - exact).lpNorm<Eigen::Infinity>(), 1e-7);  // IRLS at its floor is still ~2e-8 off
  EXPECT_LT(2 * exactCount, irlsCount) << exactCount << " vs " << irlsCount;
  // The IRLS H's covariance (the exact H's would differ by O(1): beyond k a Huber edge carries no
  // information along its residual).
  EXPECT_LT((irlsCov - exactCov).norm(), 1e-7 * irlsCov.norm());
}

TEST(GraphOptimizer, AnAcceptedStepBelowTheConvergedStepEndsTheSolve) {
  // The confirming step (a solve and an assembly) is spared; the solution is within the tolerance
  // of the fully converged one.
  auto full = makeSmallProblem(), early = makeSmallProblem();
  Optimizer fullOpt(full->graph);
  const OptimizationReport fullRep = fullOpt.optimize();
  OptimizerOptions o;
  o.convergedStepMax = 1e-3;
  Optimizer earlyOpt(early->graph, o);
  const OptimizationReport earlyRep = earlyOpt.optimize();
  EXPECT_TRUE(earlyRep.converged);
  EXPECT_EQ(earlyRep.termination, "accepted step below the converged step");
  EXPECT_LT(earlyRep.assemblies, fullRep.assemblies);
  EXPECT_LT((stateOf(earlyOpt.normalEquations()) - stateOf(fullOpt.normalEquations())).lpNorm<Eigen::Infinity>(), 1e-3);
}

TEST(GraphOptimizer, AConvergedStepBelowTheConvergedStepIsNotTaken) {
  // A step below the step tolerance that is also below convergedStepMax ends the solve where H is
  // assembled, without taking it as a polishing step (whose assembly would only confirm it).
  // Steps here: 9.2, 3.8e-2, 7.6e-4, 5.6e-6, then 1.4e-8 m (below both limits of 1e-6 m).
  OptimizerOptions polish, skip;
  polish.relativeCostTolerance = skip.relativeCostTolerance = 0.0;  // ends on the step only
  polish.absoluteStepTolerance = skip.absoluteStepTolerance = 1e-6;
  skip.convergedStepMax = 1e-6;  // the accepted steps are above it, the converged one below
  polish.convergedStepMax = 0.0;
  auto a = makeSmallProblem(), b = makeSmallProblem();
  Optimizer pa(a->graph, polish), pb(b->graph, skip);
  const OptimizationReport ra = pa.optimize(), rb = pb.optimize();
  ASSERT_TRUE(ra.converged);
  ASSERT_TRUE(rb.converged);
  EXPECT_EQ(ra.termination, "step below tolerance");
  EXPECT_EQ(rb.termination, "step below tolerance");
  EXPECT_EQ(rb.assemblies + 1, ra.assemblies);
  EXPECT_EQ(rb.factorizations, ra.factorizations);
  EXPECT_LT((stateOf(pa.normalEquations()) - stateOf(pb.normalEquations())).lpNorm<Eigen::Infinity>(), 1e-6);
  // The marginals at the solution (H assembled there) equal the polished solve's.
  const Marginals ma = pa.marginals(), mb = pb.marginals();
  const Eigen::MatrixXd ca = ma.covariance(*a->positions[1]), cb = mb.covariance(*b->positions[1]);
  EXPECT_LT((ca - cb).norm(), 1e-9 * ca.norm());
}

TEST(GraphOptimizer, GivenOrderingAndBothFactorisationsGiveTheSameSolution) {
  // The reference: NESDIS ordering computed, simplicial factor (the default).
  auto ref = makeSmallProblem();
  OptimizerOptions o;
  o.relativeCostTolerance = 1e-15;
  Optimizer reference(ref->graph, o);
  reference.optimize();
  const std::vector<int> perm = reference.solver().permutation();
  ASSERT_EQ(static_cast<int>(perm.size()), reference.normalEquations().size());
  // A re-solve of the same graph shape with that permutation given, and a supernodal factor.
  for (Factorization kind : {Factorization::Simplicial, Factorization::Supernodal, Factorization::Auto}) {
    auto p = makeSmallProblem();
    OptimizerOptions oo = o;
    oo.factorization = kind;
    Optimizer opt(p->graph, oo);
    opt.useOrdering(perm);
    const OptimizationReport rep = opt.optimize();
    EXPECT_TRUE(rep.converged) << rep.termination;
    EXPECT_EQ(rep.analyzeCount, 1);
    EXPECT_LT((stateOf(opt.normalEquations()) - stateOf(reference.normalEquations())).lpNorm<Eigen::Infinity>(), 1e-9);
    if (kind == Factorization::Simplicial) {
      std::vector<int> again = opt.solver().permutation();
      std::vector<int> sorted = again;
      std::sort(sorted.begin(), sorted.end());
      for (std::size_t k = 0; k < sorted.size(); ++k) EXPECT_EQ(sorted[k], static_cast<int>(k));  // a permutation
    }
  }
  // Not a permutation of the unknowns: refused before CHOLMOD sees it.
  auto bad = makeSmallProblem();
  Optimizer badOpt(bad->graph);
  std::vector<int> twice = perm;
  twice[1] = twice[0];
  badOpt.useOrdering(twice);
  EXPECT_THROW(badOpt.optimize(), std::invalid_argument);
}

TEST(GraphOptimizer, FactorisationChosenBySizeOfL) {
  // BySize: simplicial below the threshold on nnz(L), supernodal from it on, with the simplicial
  // analysis's permutation (no second ordering) and the same solution either way.
  auto p = makeSmallProblem();
  NormalEquations ne(p->graph);
  ne.assemble();
  const NormalEquations::SparseMatrix& h = ne.hessian();
  SparseCholesky small(Ordering::Nesdis, Factorization::BySize, 1e12), large(Ordering::Nesdis, Factorization::BySize, 1.0);
  small.analyze(h);
  large.analyze(h);
  EXPECT_FALSE(small.supernodal());
  EXPECT_TRUE(large.supernodal());
  EXPECT_EQ(small.analyzeCount(), 1);
  EXPECT_EQ(large.analyzeCount(), 1);
  ASSERT_TRUE(small.factorize(h, 1e-3));
  ASSERT_TRUE(large.factorize(h, 1e-3));
  Eigen::VectorXd xs, xl;
  small.solve(-ne.gradient(), xs);
  large.solve(-ne.gradient(), xl);
  EXPECT_LT((xs - xl).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + xs.lpNorm<Eigen::Infinity>()));
  // A threshold between nnz(H) / 4 and what L turns out to be: the kind follows nnz(L) either way.
  const double mid = 4.0 * double(h.nonZeros());
  SparseCholesky between(Ordering::Nesdis, Factorization::BySize, mid);
  between.analyze(h);
  EXPECT_EQ(between.supernodal(), between.factorNonZeros() >= mid);
  // With a given permutation as well; and the Optimizer's default picks by size (small: simplicial).
  SparseCholesky given(Ordering::Nesdis, Factorization::BySize, 1.0);
  given.analyze(h, small.permutation());
  EXPECT_TRUE(given.supernodal());
  Optimizer opt(p->graph);
  opt.optimize();
  EXPECT_FALSE(opt.solver().supernodal());
}

TEST(GraphOptimizer, MarginalsRightAfterASolveReuseItsFactorisation) {
  auto p = makeSmallProblem();
  Optimizer opt(p->graph);
  opt.optimize();
  opt.marginals();
  const int factorizations = opt.solver().factorizeCount();
  const Marginals m = opt.marginals();  // nothing moved: H and its undamped factor are current
  EXPECT_EQ(opt.solver().factorizeCount(), factorizations);
  // Moving a vertex makes both stale again.
  p->positions[2]->setValue(p->positions[2]->value() + Eigen::Vector3d(0.01, 0, 0));
  opt.marginals();
  EXPECT_EQ(opt.solver().factorizeCount(), factorizations + 1);
}

TEST(GraphOptimizer, ReplacedEdgeKeepsThePatternAndSolvesAsARebuild) {
  // Replace the first position's prior-like edge (the first edge) by a copy with another noise and
  // the same vertices: the optimiser on the modified graph equals one on a graph built that way.
  auto replacedProblem = makeSmallProblem();
  auto rebuiltProblem = makeSmallProblem();
  Graph& g = replacedProblem->graph;
  OptimizerOptions o;
  o.relativeCostTolerance = 1e-15;
  Optimizer opt(g, o);
  opt.optimize();
  // An edge over a vertex subset of edge 0 (its first vertex only) is accepted ...
  Vertex* first = g.edges()[0]->vertices()[0];
  ASSERT_EQ(std::string(first->typeName()), "Position");
  auto makePrior = [](Vertex* v, const Eigen::Vector3d& at) {
    return std::make_unique<PositionPriorEdge>(static_cast<PositionVertex*>(v), at, NoiseModel::isotropic(3, 0.05));
  };
  const Eigen::Vector3d at = static_cast<PositionVertex*>(first)->value() + Eigen::Vector3d(0.02, -0.01, 0.03);
  EXPECT_TRUE(opt.replaceEdge(0, makePrior(first, at)));
  // ... one reaching a vertex the old edge did not touch is not (H's pattern would change).
  Vertex* other = nullptr;
  for (const auto& v : g.vertices())
    if (!v->fixed() && std::find(g.edges()[0]->vertices().begin(), g.edges()[0]->vertices().end(), v.get()) ==
                           g.edges()[0]->vertices().end())
      other = v.get();
  ASSERT_NE(other, nullptr);
  if (std::string(other->typeName()) == "Position") {
    const Edge* before = g.edges()[0].get();
    EXPECT_FALSE(opt.replaceEdge(0, makePrior(other, at)));
    EXPECT_EQ(g.edges()[0].get(), before);
  }
  opt.optimize();
  Graph& h = rebuiltProblem->graph;
  Vertex* firstH = h.edges()[0]->vertices()[0];
  h.replaceEdge(0, makePrior(firstH, at));
  Optimizer fresh(h, o);
  fresh.optimize();
  EXPECT_LT((stateOf(opt.normalEquations()) - stateOf(fresh.normalEquations())).lpNorm<Eigen::Infinity>(), 1e-9);
}

TEST(GraphOptimizer, ReplacedEdgeWithMoreVerticesThanTheOldOneStillFindsItsSlots) {
  // A replacement may add vertices that are fixed (no block): then it has more vertex pairs than
  // the old edge and its slots go to the end of the flat slot array; replacing it again reuses them.
  auto replacedProblem = makeSmallProblem();
  auto rebuiltProblem = makeSmallProblem();
  const Eigen::Vector3d anchor_m(4e6, 1e6, 4.8e6);
  auto addAnchor = [&](Graph& g) {
    auto* a = g.addVertex<PositionVertex>(anchor_m);
    a->setFixed(true);
    return a;
  };
  Graph& g = replacedProblem->graph;
  PositionVertex* anchorG = addAnchor(g);
  OptimizerOptions o;
  o.relativeCostTolerance = 1e-15;
  Optimizer opt(g, o);
  opt.optimize();
  auto* first = static_cast<PositionVertex*>(g.edges()[0]->vertices()[0]);
  ASSERT_EQ(std::string(first->typeName()), "Position");
  const Eigen::Vector3d d = first->value() - anchor_m + Eigen::Vector3d(0.02, -0.01, 0.03);
  auto makeDifference = [&](PositionVertex* a, PositionVertex* x) {
    return std::make_unique<PositionDifferenceEdge>(a, x, d, NoiseModel::isotropic(3, 0.05));
  };
  ASSERT_TRUE(opt.replaceEdge(0, makeDifference(anchorG, first)));
  opt.optimize();
  Graph& h = rebuiltProblem->graph;
  PositionVertex* anchorH = addAnchor(h);
  h.replaceEdge(0, makeDifference(anchorH, static_cast<PositionVertex*>(h.edges()[0]->vertices()[0])));
  Optimizer fresh(h, o);
  fresh.optimize();
  EXPECT_LT((stateOf(opt.normalEquations()) - stateOf(fresh.normalEquations())).lpNorm<Eigen::Infinity>(), 1e-9);
  // And back to a one-vertex edge in the appended slots.
  const Eigen::Vector3d at = first->value() + Eigen::Vector3d(0.01, 0.01, -0.02);
  ASSERT_TRUE(opt.replaceEdge(0, std::make_unique<PositionPriorEdge>(first, at, NoiseModel::isotropic(3, 0.05))));
  opt.optimize();
  auto* firstH = static_cast<PositionVertex*>(h.edges()[0]->vertices()[1]);
  h.replaceEdge(0, std::make_unique<PositionPriorEdge>(firstH, at, NoiseModel::isotropic(3, 0.05)));
  Optimizer again(h, o);
  again.optimize();
  EXPECT_LT((stateOf(opt.normalEquations()) - stateOf(again.normalEquations())).lpNorm<Eigen::Infinity>(), 1e-9);
}

TEST(GraphOptimizer, VertexFixedAfterThePatternIsPinnedAsAConstant) {
  // Solve, then hold one ambiguity at a value and re-solve on the same optimiser (its unknown stays,
  // pinned): the same solution and marginals as a graph where it was fixed from the start.
  auto pinned = makeSmallProblem();
  auto fixedFromStart = makeSmallProblem();
  OptimizerOptions o;
  o.relativeCostTolerance = 1e-15;
  Optimizer opt(pinned->graph, o);
  opt.optimize();
  const int unknowns = opt.normalEquations().size();
  const double held_cyc = std::round(pinned->ambiguities[3]->cycles()) + 0.25;  // any value: a constant
  pinned->ambiguities[3]->setValue(AmbiguityVertex::Value::Constant(held_cyc));
  pinned->ambiguities[3]->setFixed(true);
  const OptimizationReport rep = opt.optimize();
  EXPECT_TRUE(rep.converged) << rep.termination;
  EXPECT_EQ(rep.analyzeCount, 1);
  EXPECT_EQ(opt.normalEquations().size(), unknowns);
  EXPECT_EQ(pinned->ambiguities[3]->cycles(), held_cyc);  // zero step on the pinned unknown
  fixedFromStart->ambiguities[3]->setValue(AmbiguityVertex::Value::Constant(held_cyc));
  fixedFromStart->ambiguities[3]->setFixed(true);
  Optimizer reference(fixedFromStart->graph, o);
  reference.optimize();
  EXPECT_EQ(reference.normalEquations().size(), unknowns - 1);
  for (std::size_t k = 0; k < pinned->positions.size(); ++k)
    EXPECT_LT((pinned->positions[k]->value() - fixedFromStart->positions[k]->value()).lpNorm<Eigen::Infinity>(), 1e-9);
  for (std::size_t s = 1; s < pinned->ambiguities.size(); ++s)
    EXPECT_NEAR(pinned->ambiguities[s]->cycles(), fixedFromStart->ambiguities[s]->cycles(), 1e-9);
  const Marginals mp = opt.marginals(), mr = reference.marginals();
  const std::vector<const Vertex*> setP{pinned->positions[5], pinned->ambiguities[1], pinned->ambiguities[4]};
  const std::vector<const Vertex*> setR{fixedFromStart->positions[5], fixedFromStart->ambiguities[1],
                                        fixedFromStart->ambiguities[4]};
  const Eigen::MatrixXd cp = mp.jointCovariance(setP), cr = mr.jointCovariance(setR);
  EXPECT_LT((cp - cr).norm(), 1e-9 * cr.norm());
  EXPECT_THROW(mp.jointCovariance({pinned->ambiguities[3]}), std::invalid_argument);
}

TEST(GraphOptimizer, PinningWithoutMovingTheValueStillReassembles) {
  // marginals() reuses H only if neither the values nor the pins changed since its assembly.
  auto p = makeSmallProblem();
  Optimizer opt(p->graph);
  opt.optimize();
  opt.marginals();
  const int factorizations = opt.solver().factorizeCount();
  p->ambiguities[2]->setFixed(true);  // same value, now a constant
  const Marginals m = opt.marginals();
  EXPECT_EQ(opt.solver().factorizeCount(), factorizations + 1);
  EXPECT_THROW(m.jointCovariance({p->ambiguities[2]}), std::invalid_argument);
  EXPECT_GT(m.jointCovariance({p->ambiguities[1]})(0, 0), 0.0);
}

namespace {
/** A prior whose cost carries a ripple far below its noise (1e-9 m on a 1 m sigma), as rounding
 *  does on ECEF-scale ranges; its Jacobian is the smooth part's. */
class RippledPriorEdge : public Edge {
 public:
  RippledPriorEdge(PositionVertex* x, const Eigen::Vector3d& prior_m)
      : Edge({x}, 3, NoiseModel::isotropic(3, 1.0)), prior_m_(prior_m) {}
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override {
    const Eigen::Vector3d& x = static_cast<const PositionVertex*>(vertices()[0])->value();
    for (int i = 0; i < 3; ++i) r(i) = x(i) - prior_m_(i) + 1e-9 * std::sin(1e9 * x(i));
    if (J) (*J)[0].setIdentity();
  }
  const char* typeName() const override { return "RippledPrior"; }

 private:
  Eigen::Vector3d prior_m_;
};
}  // namespace

TEST(GraphOptimizer, RejectionsBelowTheCostRoundingFloorEndTheSolve) {
  // At the minimum of a rippled cost the gain ratio of every further step is noise: without the
  // floor LM raises lambda and refactorises until the step is below tolerance.
  auto solve = [](double floor, Eigen::Vector3d& x, int& factorizations, std::string& termination) {
    Graph g;
    auto* v = g.addVertex<PositionVertex>(Eigen::Vector3d(3.0, -2.0, 5.0));
    g.addEdge<RippledPriorEdge>(v, Eigen::Vector3d(0.0, 0.0, 0.0));
    g.addEdge<RippledPriorEdge>(v, Eigen::Vector3d(2.0, 2.0, 2.0));
    OptimizerOptions o;
    o.costRoundingFloor = floor;
    o.relativeCostTolerance = 0.0;  // only the step and the floor end it
    o.relativeStepTolerance = 0.0;
    o.absoluteStepTolerance = 1e-13;
    o.polishingSteps = 0;
    Optimizer opt(g, o);
    const OptimizationReport rep = opt.optimize();
    EXPECT_TRUE(rep.converged) << rep.termination;
    x = v->value();
    factorizations = opt.solver().factorizeCount();
    termination = rep.termination;
  };
  Eigen::Vector3d withFloor, without;
  int withCount = 0, withoutCount = 0;
  std::string withWhy, withoutWhy;
  solve(1e-8, withFloor, withCount, withWhy);
  solve(0.0, without, withoutCount, withoutWhy);
  EXPECT_EQ(withWhy, "predicted decrease below the cost's rounding floor");
  EXPECT_NE(withoutWhy, withWhy);
  EXPECT_LT((withFloor - Eigen::Vector3d::Ones()).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_LT((without - Eigen::Vector3d::Ones()).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_LT(withCount + 3, withoutCount);
}

TEST(GraphOptimizer, PermutedHessianFactorisesToTheSameBits) {
  // H laid out as the triangle of P H P^T that CHOLMOD factorises (NormalEquations::permute) gives
  // the factor cholmod_factorize gives from the natural upper H, bit for bit, simplicial (upper
  // triangle) and supernodal (lower), permuted after the assembly (values moved) or before it (the
  // Optimizer's way: analysed from the pattern alone), also after re-assembling.
  test_support::RtkShapedOptions options;
  options.epochs = 300;
  options.motionEdges = true;
  for (int variant = 0; variant < 4; ++variant) {
    const Factorization kind = variant < 2 ? Factorization::Simplicial : Factorization::Supernodal;
    const bool beforeAssembly = variant % 2 == 1;
    auto natural = test_support::makeRtkShapedProblem(options);
    auto permuted = test_support::makeRtkShapedProblem(options);
    NormalEquations a(natural->graph), b(permuted->graph);
    a.assemble();
    SparseCholesky sa(Ordering::Nesdis, kind), sb(Ordering::Nesdis, kind);
    sa.analyze(a.hessian());
    if (beforeAssembly) {
      EXPECT_EQ(b.hessian().nonZeros(), 0);  // no values before the first assembly
      sb.analyze(b.pattern());
      b.permute(sb.permutation(), sb.permutedLower());
      b.assemble();
    } else {
      b.assemble();
      sb.analyze(b.hessian());
      b.permute(sb.permutation(), sb.permutedLower());
    }
    ASSERT_EQ(sa.permutation(), sb.permutation());
    ASSERT_EQ(sb.permutedLower(), kind == Factorization::Supernodal);
    const Eigen::MatrixXd full = NormalEquations::SparseMatrix(a.hessian().selfadjointView<Eigen::Upper>());
    EXPECT_TRUE(b.permuted());
    EXPECT_THROW(b.permute(sb.permutation(), sb.permutedLower()), std::logic_error);
    // The layout: P H P^T's triangle, rows ascending in every column.
    const NormalEquations::SparseMatrix& t = b.hessian();
    const std::vector<int> perm = sb.permutation();
    for (int c = 0; c < t.cols(); ++c)
      for (int q = t.outerIndexPtr()[c]; q < t.outerIndexPtr()[c + 1]; ++q) {
        const int r = t.innerIndexPtr()[q];
        EXPECT_TRUE(sb.permutedLower() ? r >= c : r <= c);
        if (q > t.outerIndexPtr()[c]) {
          EXPECT_LT(t.innerIndexPtr()[q - 1], r);
        }
        EXPECT_EQ(t.valuePtr()[q], full(perm[static_cast<size_t>(r)], perm[static_cast<size_t>(c)]));
      }
    EXPECT_EQ(t.nonZeros(), a.hessian().nonZeros());
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {  // re-assembled at other values into the permuted layout
        Eigen::VectorXd x;
        a.getState(x);
        x.array() += 0.01;
        a.setState(x);
        b.setState(x);
        a.assemble();
        b.assemble();
      }
      ASSERT_TRUE(sa.factorize(a.hessian(), 1e-3));
      ASSERT_TRUE(sb.factorizePermuted(b.hessian(), 1e-3));
      const cholmod_factor* fa = sa.cholmodFactor();
      const cholmod_factor* fb = sb.cholmodFactor();
      ASSERT_EQ(fa->is_super, fb->is_super);
      ASSERT_EQ(fa->is_ll, fb->is_ll);
      const size_t values = fa->is_super ? fa->xsize : static_cast<size_t>(static_cast<const int*>(fa->p)[fa->n]);
      ASSERT_EQ(fa->xsize, fb->xsize);
      EXPECT_EQ(0, std::memcmp(fa->x, fb->x, values * sizeof(double))) << (fa->is_super ? "supernodal" : "simplicial");
      Eigen::VectorXd xa, xb;
      sa.solve(-a.gradient(), xa);
      sb.solve(-b.gradient(), xb);
      EXPECT_TRUE(xa == xb);
    }
  }
  // A permutation that is none is refused.
  auto p = makeSmallProblem();
  NormalEquations ne(p->graph);
  std::vector<int> twice(static_cast<size_t>(ne.size()), 0);
  EXPECT_THROW(ne.permute(twice, true), std::invalid_argument);
  EXPECT_FALSE(ne.permuted());
}

TEST(GraphOptimizer, LaysHOutPermutedAfterItsAnalysis) {
  // The optimiser factorises the permuted layout (its solutions are checked against dense
  // Gauss-Newton above); marginals read the same factor.
  auto p = makeSmallProblem();
  Optimizer opt(p->graph);
  EXPECT_FALSE(opt.normalEquations().permuted());
  opt.optimize();
  EXPECT_TRUE(opt.normalEquations().permuted());
  const NormalEquations natural(p->graph);
  EXPECT_EQ(opt.normalEquations().hessian().nonZeros(), natural.pattern().outer[natural.size()]);
}

TEST(GraphOptimizer, ReleasedFactorRefactorisesToTheSameBits) {
  // releaseFactor frees L's values between solves; the next factorisation allocates them again
  // and gives the same factor (simplicial and supernodal), and an optimiser re-solves as before.
  test_support::RtkShapedOptions options;
  options.epochs = 200;
  for (auto kind : {Factorization::Simplicial, Factorization::Supernodal}) {
    auto p = test_support::makeRtkShapedProblem(options);
    NormalEquations ne(p->graph);
    SparseCholesky chol(Ordering::Nesdis, kind);
    chol.analyze(ne.pattern());
    ne.permute(chol.permutation(), chol.permutedLower());
    ne.assemble();
    ASSERT_TRUE(chol.factorizePermuted(ne.hessian(), 1e-3));
    const cholmod_factor* f = chol.cholmodFactor();
    const size_t values = f->is_super ? f->xsize : static_cast<size_t>(static_cast<const int*>(f->p)[f->n]);
    const std::vector<double> before(static_cast<const double*>(f->x), static_cast<const double*>(f->x) + values);
    Eigen::VectorXd x0, x1;
    chol.solve(-ne.gradient(), x0);
    chol.releaseFactor();
    EXPECT_EQ(chol.cholmodFactor()->xtype, CHOLMOD_PATTERN);
    EXPECT_EQ(chol.supernodal(), kind == Factorization::Supernodal);
    ASSERT_TRUE(chol.factorizePermuted(ne.hessian(), 1e-3));
    f = chol.cholmodFactor();
    ASSERT_EQ(f->is_super ? f->xsize : static_cast<size_t>(static_cast<const int*>(f->p)[f->n]), values);
    EXPECT_EQ(0, std::memcmp(before.data(), f->x, values * sizeof(double)));
    chol.solve(-ne.gradient(), x1);
    EXPECT_TRUE(x0 == x1);
  }
  auto a = makeSmallProblem(), b = makeSmallProblem();
  Optimizer oa(a->graph), ob(b->graph);
  oa.optimize();
  ob.optimize();
  ob.releaseFactor();
  EXPECT_TRUE(stateOf(oa.normalEquations()) == stateOf(ob.normalEquations()));
  const auto firstFree = [](const Graph& g) {
    for (const auto& v : g.vertices())
      if (!v->fixed()) return static_cast<const Vertex*>(v.get());
    return static_cast<const Vertex*>(nullptr);
  };
  const auto ma = oa.marginals().blockDiagonal({firstFree(a->graph)});
  const auto mb = ob.marginals().blockDiagonal({firstFree(b->graph)});  // factorised again
  EXPECT_TRUE(ma.front() == mb.front());
}

TEST(GraphOptimizer, TheComputedOrderingIsKeptThroughAGivenPermutation) {
  // What the stage line reports: a graph's re-solves analyse with the first solve's permutation.
  auto p = makeSmallProblem();
  NormalEquations ne(p->graph);
  ne.assemble();
  SparseCholesky amd(Ordering::Amd), nesdis(Ordering::Nesdis);
  EXPECT_EQ(amd.computedOrdering(), -1);
  EXPECT_STREQ(cholmodOrderingName(amd.computedOrdering()), "none");
  amd.analyze(ne.hessian());
  nesdis.analyze(ne.hessian());
  EXPECT_STREQ(cholmodOrderingName(amd.computedOrdering()), "AMD");
  EXPECT_STREQ(cholmodOrderingName(nesdis.computedOrdering()), "NESDIS");
  nesdis.analyze(ne.hessian(), amd.permutation());
  EXPECT_STREQ(cholmodOrderingName(nesdis.selectedOrdering()), "given");
  EXPECT_STREQ(cholmodOrderingName(nesdis.computedOrdering()), "NESDIS");
  EXPECT_EQ(nesdis.permutation(), amd.permutation());
}
