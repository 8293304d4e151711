// The sparse LM/GN optimiser against a dense solver, on gauge-free and robust problems, and the
// once-only symbolic analysis.
#include "small_problem.h"

#include <gss/graph/optimizer.h>

#include <gtest/gtest.h>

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
