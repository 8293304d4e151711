// Marginal covariances from the sparse factor against the dense inverse of H, and a synthetic
// RTK-shaped graph (2000 epochs x 3 + ~66 SD-ambiguity arcs) solved to the truth within its sigmas.
#include "rtk_shaped_problem.h"
#include "small_problem.h"

#include <gss/graph/optimizer.h>

#include <gtest/gtest.h>

using namespace gss::graph;

TEST(GraphMarginals, EqualTheDenseInverseBlocks) {
  // Forward paths through supernodes or simplicial columns, selected inversion on the solver's own
  // simplicial factor or on a simplicial copy of a supernodal one.
  const std::pair<Factorization, Ordering> cases[] = {
      {Factorization::Simplicial, Ordering::Amd},  {Factorization::Simplicial, Ordering::Nesdis},
      {Factorization::Simplicial, Ordering::Metis}, {Factorization::Supernodal, Ordering::Amd},
      {Factorization::Supernodal, Ordering::Nesdis}, {Factorization::Supernodal, Ordering::Metis}};
  for (const auto& [kind, ordering] : cases) {
    auto p = test_support::makeSmallProblem();
    OptimizerOptions o;
    o.ordering = ordering;
    o.factorization = kind;
    Optimizer opt(p->graph, o);
    opt.optimize();
    const Marginals marginals = opt.marginals();
    Eigen::MatrixXd a;
    Eigen::VectorXd b;
    test_support::denseLinearSystem(p->graph, a, b);
    const Eigen::MatrixXd inverse = (a.transpose() * a).inverse();
    // Joint covariance of a chosen set (as LAMBDA needs): positions 3 and 7, ambiguities 1, 4, 5.
    const std::vector<const Vertex*> set{p->positions[3], p->ambiguities[4], p->positions[7], p->ambiguities[1],
                                         p->ambiguities[5]};
    const Eigen::MatrixXd joint = marginals.jointCovariance(set);
    std::vector<int> idx;
    for (const Vertex* v : set)
      for (int k = 0; k < v->dimension(); ++k) idx.push_back(v->stateOffset() + k);
    for (size_t r = 0; r < idx.size(); ++r)
      for (size_t c = 0; c < idx.size(); ++c)
        EXPECT_NEAR(joint(r, c), inverse(idx[r], idx[c]), 1e-9 * inverse.diagonal().maxCoeff()) << orderingName(ordering);
    // Diagonal blocks of every free vertex by selected inversion (Takahashi).
    std::vector<const Vertex*> all;
    for (const auto& v : p->graph.vertices())
      if (!v->fixed()) all.push_back(v.get());
    const std::vector<Eigen::MatrixXd> blocks = marginals.blockDiagonal(all);
    for (size_t i = 0; i < all.size(); ++i) {
      const Eigen::MatrixXd expected = inverse.block(all[i]->stateOffset(), all[i]->stateOffset(), all[i]->dimension(),
                                                     all[i]->dimension());
      EXPECT_LT((blocks[i] - expected).norm(), 1e-9 * expected.norm()) << all[i]->typeName() << " " << orderingName(ordering);
    }
  }
}

TEST(GraphMarginals, RepeatedRequestsReadTheKeptForwardPathsBitForBit) {
  // Overlapping sets (as graph AR's windows and hypothesis pairs ask), a vertex twice in one set,
  // and a selected inversion of a supernodal factor in between (it converts the factor, so the kept
  // paths must go): every covariance equals a fresh object's bit for bit.
  for (const Factorization kind : {Factorization::Simplicial, Factorization::Supernodal}) {
    auto p = test_support::makeSmallProblem();
    OptimizerOptions o;
    o.factorization = kind;
    Optimizer opt(p->graph, o);
    opt.optimize();
    const Marginals kept = opt.marginals();
    const std::vector<const Vertex*> first{p->ambiguities[1], p->ambiguities[4], p->positions[3]};
    const std::vector<const Vertex*> second{p->ambiguities[4], p->ambiguities[5], p->ambiguities[4], p->positions[3]};
    const Eigen::MatrixXd a1 = kept.jointCovariance(first), a2 = kept.jointCovariance(second);
    EXPECT_EQ(a1, opt.marginals().jointCovariance(first));
    EXPECT_EQ(a2, opt.marginals().jointCovariance(second));
    EXPECT_EQ(a2.row(0), a2.row(2));  // the repeated vertex
    std::vector<const Vertex*> all;
    for (const auto& v : p->graph.vertices())
      if (!v->fixed()) all.push_back(v.get());
    kept.blockDiagonal(all);
    EXPECT_EQ(kept.jointCovariance(second), opt.marginals().jointCovariance(second));
  }
}

TEST(GraphRtkShaped, ConvergesToTheTruthWithinItsSigmas) {
  test_support::RtkShapedOptions options;  // 2000 epochs, 12 satellites, 5-6 arcs each
  auto p = test_support::makeRtkShapedProblem(options);
  OptimizerOptions o;
  o.absoluteStepTolerance = 1e-7;
  Optimizer opt(p->graph, o);
  const OptimizationReport rep = opt.optimize();
  EXPECT_TRUE(rep.converged) << rep.termination;
  EXPECT_EQ(rep.analyzeCount, 1);
  EXPECT_GE(p->arcs.size(), 60u);
  const Marginals marginals = opt.marginals();
  std::vector<const Vertex*> positions(p->positions.begin(), p->positions.end());
  const auto positionCov = marginals.blockDiagonal(positions);
  // Normalised errors e^T C^-1 e ~ chi2(3): mean 3 if the solution and its covariance are right.
  double chi2 = 0.0, maxError = 0.0;
  for (size_t k = 0; k < positions.size(); ++k) {
    const Eigen::Vector3d e = p->positions[k]->value() - p->truePositions_m[k];
    chi2 += e.dot(positionCov[k].ldlt().solve(e));
    maxError = std::max(maxError, e.norm());
  }
  chi2 /= static_cast<double>(positions.size());
  // A few blocks (< 2 % of the unknowns) come from forward paths instead of the selected inversion:
  // the same numbers.
  std::vector<const Vertex*> freeArcs, everything(positions);
  for (auto* a : p->arcs)
    if (!a->fixed()) freeArcs.push_back(a);
  ASSERT_GE(freeArcs.size(), 41u);
  everything.insert(everything.end(), freeArcs.begin(), freeArcs.end());
  const auto all = marginals.blockDiagonal(everything);  // selected inversion
  const std::vector<const Vertex*> few{p->positions[0], p->positions[999], p->positions[1999], freeArcs[3], freeArcs[40]};
  const auto fewBlocks = marginals.blockDiagonal(few);  // forward paths
  const std::size_t np = positions.size();
  const std::size_t index[] = {0, 999, 1999, np + 3, np + 40};
  for (std::size_t k = 0; k < 5; ++k)
    EXPECT_LT((fewBlocks[k] - all[index[k]]).norm(), 1e-9 * all[index[k]].norm()) << k;
  const Eigen::MatrixXd joint = marginals.jointCovariance({freeArcs[3], freeArcs[40]});
  EXPECT_NEAR(joint(1, 1), all[np + 40](0, 0), 1e-9 * joint(1, 1));
  EXPECT_GT(chi2, 2.0);
  EXPECT_LT(chi2, 4.5);
  EXPECT_LT(maxError, 0.05);
  std::vector<const Vertex*> free;
  std::vector<double> truth;
  for (size_t a = 0; a < p->arcs.size(); ++a)
    if (!p->arcs[a]->fixed()) {
      free.push_back(p->arcs[a]);
      truth.push_back(p->trueAmbiguities_cyc[a]);
    }
  const Eigen::MatrixXd ambCov = marginals.jointCovariance(free);
  Eigen::VectorXd e(static_cast<Eigen::Index>(free.size()));
  for (size_t a = 0; a < free.size(); ++a)
    e(static_cast<Eigen::Index>(a)) = static_cast<const AmbiguityVertex*>(free[a])->cycles() - truth[a];
  const double ambChi2 = e.dot(ambCov.ldlt().solve(e)) / static_cast<double>(free.size());
  EXPECT_GT(ambChi2, 0.4);
  EXPECT_LT(ambChi2, 2.0);
  EXPECT_LT(e.lpNorm<Eigen::Infinity>(), 0.5);
  std::printf("RTK-shaped: %d unknowns, %zu iterations, chi2/3dof %.2f, max pos err %.4f m, amb chi2/dof %.2f, max amb err %.3f cyc\n",
              rep.unknowns, rep.iterations.size(), chi2, maxError, ambChi2, e.lpNorm<Eigen::Infinity>());
}
