// The sliding-window GSSM: the dense marginal prior edge (numerical Jacobian, cost identity), the
// Schur-complement marginalisation against the full solve of a linear problem, the gauge hand-over
// (common-shift removal) against the information on differences, and the window solver on
// synthetic sessions (tests/unit/rtk/synthetic_session.h): N >= the session equals the global
// graph's float solution, a short window fixes the true integers with bounded state.
#include <gss/graph/edges.h>
#include <gss/graph/graph.h>
#include <gss/graph/gssm_builder.h>
#include <gss/graph/marginals.h>
#include <gss/graph/gssm_window.h>
#include <gss/graph/marginal_prior_edge.h>
#include <gss/graph/optimizer.h>
#include <gss/rtk/rtk_processor.h>
#include <gss/rtk/slip_detector.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <gtest/gtest.h>

#include <random>

#include "../rtk/synthetic_session.h"
#include "covariance_ratio.h"
#include "glonass_session.h"
#include "synthetic_filter_options.h"
#include "numeric_jacobian.h"

using namespace gss;
using namespace gss::graph;
using gss::graph::test_support::expectJacobiansMatch;
using gss::rtk::test::SyntheticSession;

namespace {

Eigen::MatrixXd randomSpd(int n, unsigned seed, int rank = -1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  const int k = rank < 0 ? n + 2 : rank;
  Eigen::MatrixXd A(k, n);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = nd(rng);
  return A.transpose() * A;
}

Eigen::VectorXd randomVector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = nd(rng);
  return v;
}

/** The prior's cost 1/2 dx^T H dx - b^T dx from its residual: 1/2 |r|^2 - 1/2 |d|^2. */
double priorCostFromEdge(const MarginalPriorEdge& e, const Eigen::VectorXd& d) {
  Eigen::VectorXd r(e.residualDimension());
  e.evaluateError(r, nullptr);
  return 0.5 * r.squaredNorm() - 0.5 * d.squaredNorm();
}

}  // namespace

TEST(MarginalPriorEdge, JacobianAndCostMatchTheInformationForm) {
  Graph g;
  auto* x = g.addVertex<PositionVertex>(Eigen::Vector3d(1.0, -2.0, 0.5));
  auto* n = g.addVertex<AmbiguityVertex>(3.25);
  auto* y = g.addVertex<PositionVertex>(Eigen::Vector3d(0.3, 0.2, -0.1));
  const Eigen::MatrixXd H = randomSpd(7, 3);
  const Eigen::VectorXd b = randomVector(7, 4), x0 = randomVector(7, 5);
  MarginalPriorEdge e({x, n, y}, H, b, x0);
  EXPECT_EQ(e.residualDimension(), 7);
  expectJacobiansMatch(e, 1e-3, 1e-8);
  Eigen::VectorXd xv(7);
  xv << x->value(), n->cycles(), y->value();
  const Eigen::VectorXd dx = xv - x0;
  const MarginalPriorEdge::SquareRoot f = MarginalPriorEdge::squareRoot(H, b);
  EXPECT_NEAR(priorCostFromEdge(e, f.d), 0.5 * dx.dot(H * dx) - b.dot(dx), 1e-9);
  EXPECT_LT((f.R.transpose() * f.R - H).norm(), 1e-9 * H.norm());
  EXPECT_LT((f.R.transpose() * f.d - b).norm(), 1e-9);
}

TEST(MarginalPriorEdge, SemiDefiniteInformationKeepsItsRank) {
  Graph g;
  auto* x = g.addVertex<PositionVertex>(Eigen::Vector3d(0.1, 0.2, 0.3));
  auto* n = g.addVertex<AmbiguityVertex>(-1.5);
  const Eigen::MatrixXd H = randomSpd(4, 7, 2);  // rank 2
  const Eigen::VectorXd b = H * randomVector(4, 8);  // in the range of H
  MarginalPriorEdge e({x, n}, H, b, Eigen::VectorXd::Zero(4));
  EXPECT_EQ(e.residualDimension(), 2);
  expectJacobiansMatch(e, 1e-3, 1e-8);
  Eigen::VectorXd xv(4);
  xv << x->value(), n->cycles();
  EXPECT_NEAR(priorCostFromEdge(e, MarginalPriorEdge::squareRoot(H, b).d), 0.5 * xv.dot(H * xv) - b.dot(xv), 1e-9);
}

TEST(MarginalPriorEdge, RejectsBadInput) {
  Graph g;
  auto* x = g.addVertex<PositionVertex>();
  EXPECT_THROW(MarginalPriorEdge({x}, Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)),
               std::invalid_argument);
  EXPECT_THROW(MarginalPriorEdge({x}, Eigen::MatrixXd::Zero(3, 3), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
  Eigen::MatrixXd nanH = Eigen::MatrixXd::Identity(3, 3);
  nanH(1, 1) = std::nan("");
  EXPECT_THROW(MarginalPriorEdge({x}, nanH, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

namespace {

/** A linear chain: positions x_0..x_4 with priors and relative edges, one ambiguity tied to x_0 and
 *  x_2 by a linear "phase" edge (a difference edge on a 1-D vertex is not available: an ambiguity
 *  prior plus the chain). Returns the vertices; edges touching x_0 are collected in `touching0`. */
struct Chain {
  std::vector<PositionVertex*> x;
  AmbiguityVertex* n = nullptr;
};

Chain buildChain(Graph& g, int first, std::vector<Edge*>* touching) {
  Chain c;
  const Eigen::Vector3d start[5] = {{1, 2, 3}, {1.5, 2.2, 2.9}, {2.1, 2.1, 3.3}, {2.4, 2.6, 3.1}, {3.0, 2.5, 3.6}};
  for (int k = 0; k < 5; ++k) c.x.push_back(k >= first ? g.addVertex<PositionVertex>(start[k] + Eigen::Vector3d(0.3, -0.2, 0.4)) : nullptr);
  c.n = g.addVertex<AmbiguityVertex>(0.7);
  auto add = [&](Edge* e, bool touches0) {
    if (touches0 && touching) touching->push_back(e);
  };
  Eigen::Matrix3d cov;
  cov << 0.04, 0.01, 0.0, 0.01, 0.09, 0.02, 0.0, 0.02, 0.16;
  for (int k = first; k < 5; ++k)
    add(g.addEdge<PositionPriorEdge>(c.x[std::size_t(k)], start[k], NoiseModel::fromCovariance(cov * (1 + k))), k == 0);
  for (int k = first + 1; k < 5; ++k)
    add(g.addEdge<PositionDifferenceEdge>(c.x[std::size_t(k - 1)], c.x[std::size_t(k)], start[k] - start[k - 1] + Eigen::Vector3d(0.01 * k, -0.02, 0.03),
                                          NoiseModel::isotropic(3, 0.05)),
        k - 1 == 0);
  add(g.addEdge<AmbiguityPriorEdge>(c.n, 2.0, 0.5), false);
  return c;
}

}  // namespace

TEST(Marginalization, EliminatingAVertexOfALinearProblemKeepsTheSolutionOfTheRest) {
  // Full solve of x_0..x_4 (+ n).
  Graph full;
  Chain cf = buildChain(full, 0, nullptr);
  OptimizerOptions oo;
  oo.method = OptimizerOptions::Method::GaussNewton;
  Optimizer(full, oo).optimize();
  // Marginalise x_0 at the start values (the problem is linear: exact anywhere).
  Graph withAll;
  std::vector<Edge*> touching;
  Chain ca = buildChain(withAll, 0, &touching);
  const DensePrior prior = marginalizeVertices(touching, {ca.x[0]});
  ASSERT_EQ(prior.vertices.size(), 1u);
  EXPECT_EQ(prior.vertices[0], ca.x[1]);
  // The rest with the prior instead of x_0 and its edges.
  Graph rest;
  Chain cr = buildChain(rest, 1, nullptr);
  rest.addEdge<MarginalPriorEdge>(std::vector<Vertex*>{cr.x[1]}, prior.information, prior.informationVector,
                                  prior.linearizationPoint);
  Optimizer(rest, oo).optimize();
  for (int k = 1; k < 5; ++k) EXPECT_LT((cr.x[std::size_t(k)]->value() - cf.x[std::size_t(k)]->value()).norm(), 1e-9) << k;
  EXPECT_NEAR(cr.n->cycles(), cf.n->cycles(), 1e-9);
  // Marginalising twice (x_1 from the rest with its prior, the window's merge) stays exact.
  std::vector<Edge*> touching1;
  for (const std::unique_ptr<Edge>& e : rest.edges())
    for (const Vertex* v : e->vertices())
      if (v == cr.x[1]) {
        touching1.push_back(e.get());
        break;
      }
  const DensePrior prior2 = marginalizeVertices(touching1, {cr.x[1]});
  Graph rest2;
  Chain cr2 = buildChain(rest2, 2, nullptr);
  rest2.addEdge<MarginalPriorEdge>(std::vector<Vertex*>{cr2.x[2]}, prior2.information, prior2.informationVector,
                                   prior2.linearizationPoint);
  Optimizer(rest2, oo).optimize();
  for (int k = 2; k < 5; ++k) EXPECT_LT((cr2.x[std::size_t(k)]->value() - cf.x[std::size_t(k)]->value()).norm(), 1e-9) << k;
  // The marginal covariance of x_1 equals the full problem's.
  Optimizer fullOpt(full, oo);
  Optimizer restOpt(rest, oo);
  EXPECT_LT((restOpt.marginals().covariance(*cr.x[1]) - fullOpt.marginals().covariance(*cf.x[1])).norm(), 1e-9);
}

TEST(Marginalization, RejectsAFixedOrUntouchedVertex) {
  Graph g;
  auto* x = g.addVertex<PositionVertex>();
  auto* y = g.addVertex<PositionVertex>();
  Edge* e = g.addEdge<PositionPriorEdge>(x, Eigen::Vector3d::Zero(), NoiseModel::isotropic(3, 1.0));
  EXPECT_THROW(marginalizeVertices({e}, {y}), std::invalid_argument);
  x->setFixed(true);
  EXPECT_THROW(marginalizeVertices({e}, {x}), std::invalid_argument);
}

TEST(Marginalization, AnEliminatedDirectionWithoutInformationPassesNoneOn) {
  // n is seen only by a prior whose information on it is zero: eliminating it leaves x's prior as it is.
  Graph g;
  auto* x = g.addVertex<PositionVertex>(Eigen::Vector3d(1, 2, 3));
  auto* n = g.addVertex<AmbiguityVertex>(0.5);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(4, 4);
  H.topLeftCorner(3, 3) = randomSpd(3, 21);
  const Eigen::VectorXd b = (Eigen::VectorXd(4) << 0.1, -0.2, 0.3, 0.0).finished();
  Edge* e = g.addEdge<MarginalPriorEdge>(std::vector<Vertex*>{x, n}, H, b, Eigen::VectorXd::Zero(4));
  const DensePrior p = marginalizeVertices({e}, {n});
  ASSERT_EQ(p.vertices.size(), 1u);
  EXPECT_LT((p.information - H.topLeftCorner(3, 3)).norm(), 1e-9 * H.norm());
  // At x0 = (1, 2, 3) the gradient is H (x - 0) - b: the information vector at the new point.
  EXPECT_LT((p.informationVector - (b.head(3) - H.topLeftCorner(3, 3) * x->value())).norm(), 1e-9 * H.norm());
  EXPECT_TRUE(p.information.allFinite());
}

TEST(Marginalization, CommonShiftRemovalLeavesTheInformationOnDifferences) {
  // Arcs N_1, N_2 known relative to a held pivot with information K (their "prior"). Once the pivot
  // is gone only N_1 - N_2 is information: K' = c v v^T, v = (1, -1), c = 1 / var(N_1 - N_2).
  // A position (3 unknowns) coupled to the arcs stays as it is along directions without shift.
  const Eigen::MatrixXd K = randomSpd(5, 11);  // x (3), N_1, N_2
  const Eigen::VectorXd b = randomVector(5, 12);
  Eigen::MatrixXd H = K;
  Eigen::VectorXd bb = b;
  ASSERT_TRUE(removeCommonShift(H, bb, {3, 4}));
  Eigen::VectorXd u = Eigen::VectorXd::Zero(5);
  u(3) = u(4) = 1.0;
  EXPECT_LT((H * u).norm(), 1e-9 * K.norm());
  EXPECT_NEAR(u.dot(bb), 0.0, 1e-9);
  // The marginal of (x, N_1 - N_2) from K equals the one from H (on the range of H).
  Eigen::MatrixXd T(4, 5);  // (x, d) = T (x, N_1, N_2)
  T.setZero();
  T.topLeftCorner(3, 3).setIdentity();
  T(3, 3) = 1.0;
  T(3, 4) = -1.0;
  const Eigen::MatrixXd covK = T * K.inverse() * T.transpose();
  // H in the coordinates (x, d, s) with N_1 = s + d/2, N_2 = s - d/2 does not depend on s.
  Eigen::MatrixXd S(5, 4);
  S.setZero();
  S.topLeftCorner(3, 3).setIdentity();
  S(3, 3) = 0.5;
  S(4, 3) = -0.5;
  const Eigen::MatrixXd Hd = S.transpose() * H * S;
  EXPECT_LT((Hd.inverse() - covK).norm(), 1e-8 * covK.norm());
  // No shift seen: unchanged.
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(4, 4);
  Eigen::VectorXd pb = Eigen::VectorXd::Zero(4);
  P(3, 3) = 0.0;
  EXPECT_FALSE(removeCommonShift(P, pb, {3}));
}

namespace {

rtk::RtkOptions filterOptions() { return test_support::syntheticSessionFilterOptions(); }

struct Prepared {
  SyntheticSession s = SyntheticSession::standard();
  std::vector<rtk::ArcInfo> arcs;
  rtk::FilterTrajectory forward;
};

/** G24 (index 5) lost for [40, 50); with `holeForAll` every satellite for [70, 80) (new arcs). */
void prepare(Prepared& p, int epochs, bool holeForAll, double codeNoise_m, double phaseNoise_m) {
  p.s.codeNoise_m = codeNoise_m;
  p.s.phaseNoise_m = phaseNoise_m;
  p.s.build(epochs, [&](int e, int i) { return !(i == 5 && e >= 40 && e < 50) && !(holeForAll && e >= 70 && e < 80); });
  rtk::SlipDetector d(filterOptions());
  p.arcs = d.run(p.s.store);
  p.forward = rtk::runPass(filterOptions(), p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
}

GssmOptions floatOptions() {
  GssmOptions go;
  go.ambiguityResolution = false;
  go.reweightPasses = 0;
  go.maxSplitPasses = 0;
  go.postfitSigmaFactor = 0;
  return go;
}

}  // namespace

TEST(SlidingWindowSolver, WindowAsLongAsTheSessionEqualsTheGlobalFloatSolution) {
  Prepared p;
  prepare(p, 100, true, 0.3, 0.003);
  GssmOptions go = floatOptions();
  // The window weights code in the session's first epochs with the filter's ratio (a window
  // without a past converges on code as a fresh filter): with the graph's ratio equal to it, the
  // two models are the same.
  go.codePhaseRatio = go.codePhaseRatioWithoutDoppler = filterOptions().codePhaseRatio;
  go.jerkSqrtPsdH = go.windowJerkSqrtPsdH;  // the window's motion model in the global graph too
  go.jerkSqrtPsdV = go.windowJerkSqrtPsdV;
  // The global graph's float solution: the whole session built by GssmBuilder, LM, marginals.
  GssmBuilder builder(filterOptions(), go, p.s.store);
  GssmState st = builder.initialState(p.forward, p.arcs);
  builder.updateGauge(st);
  GssmGraph global;
  builder.build(st, global);
  OptimizerOptions oo;
  oo.ordering = go.ordering;
  oo.maxIterations = go.maxIterations;
  oo.absoluteStepTolerance = 1e-6;
  Optimizer optimizer(global.graph, oo);
  optimizer.optimize();
  const Marginals marginals = optimizer.marginals();
  const std::vector<const Vertex*> pv(global.positions.begin(), global.positions.end());
  const std::vector<Eigen::MatrixXd> cov = marginals.blockDiagonal(pv);
  WindowReport r;
  const std::vector<rtk::CombinedEpoch> win =
      SlidingWindowSolver::solve(filterOptions(), go, p.s.store, p.forward, p.arcs, 200, &r);
  ASSERT_EQ(win.size(), global.positions.size());
  ASSERT_EQ(win.size(), 90u);
  for (std::size_t k = 0; k < win.size(); ++k) {
    EXPECT_EQ(win[k].time - st.times[k], 0.0);
    EXPECT_LT((win[k].position_m - global.positions[k]->value()).norm(), 1e-5) << k;
    // Flushing marginalises epoch by epoch: the marginal covariances stay those of the batch.
    EXPECT_LT((win[k].covariance_m2 - cov[k]).norm(), 1e-6 * cov[k].norm() + 1e-12) << k;
    EXPECT_EQ(win[k].status, rtk::EpochStatus::Float);
  }
  EXPECT_EQ(r.marginalisations, 90u);
}

TEST(SlidingWindowSolver, FixedLagOutputEqualsTheBatchUpToTheLagAcrossGaugeHandOvers) {
  // G03/G07/G11 set at 60 s, G14..G28 rise at 30 s: the pivots (arcs of the first three) end while
  // the lattice goes on, so the gauge is handed over. A fixed-lag smoother's epoch k is the batch
  // solution of epochs [0, k + N - 1] at k: marginalisation and hand-over must not change it.
  Prepared p;
  p.s.codeNoise_m = 0.3;
  p.s.phaseNoise_m = 0.003;
  p.s.build(120, [](int e, int i) { return i < 3 ? e < 60 : e >= 30; });
  rtk::RtkOptions o = filterOptions();
  o.arMode = rtk::ArMode::Off;
  rtk::SlipDetector d(o);
  p.arcs = d.run(p.s.store);
  p.forward = rtk::runPass(o, p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
  GssmOptions go = floatOptions();
  go.codePhaseRatio = go.codePhaseRatioWithoutDoppler = o.codePhaseRatio;  // the same code weight in the first epochs (see above)
  go.jerkSqrtPsdH = go.windowJerkSqrtPsdH;  // the window's motion model in the batch too
  go.jerkSqrtPsdV = go.windowJerkSqrtPsdV;
  const int N = 10;
  WindowReport r;
  const std::vector<rtk::CombinedEpoch> win = SlidingWindowSolver::solve(o, go, p.s.store, p.forward, p.arcs, N, &r);
  ASSERT_EQ(win.size(), 120u);
  EXPECT_GE(r.handovers, 2u);  // L1 and L2
  GssmBuilder builder(o, go, p.s.store);
  OptimizerOptions oo;
  oo.maxIterations = go.maxIterations;
  oo.absoluteStepTolerance = 1e-7;
  double worst = 0;
  for (std::size_t k = 0; k < win.size(); ++k) {
    rtk::FilterTrajectory upTo = p.forward;
    upTo.epochs.resize(std::min(upTo.epochs.size(), k + std::size_t(N)));
    GssmState st = builder.initialState(upTo, p.arcs);
    builder.updateGauge(st);
    GssmGraph batch;
    builder.build(st, batch);
    Optimizer(batch.graph, oo).optimize();
    worst = std::max(worst, (win[k].position_m - batch.positions[k]->value()).norm());
  }
  // Measured 6.4e-5 m (the prior's fixed linearisation point, LM tolerances); without the common
  // shift removal at the hand-over 1.4 cm.
  EXPECT_LT(worst, 3e-4);
}

TEST(SlidingWindowSolver, TheStatusSinkGetsEveryOutputEpochOnceWithItsGroupsResiduals) {
  // Noise-free but for 2 cm more phase on G07 L1 at epoch 30: in the window that outputs epoch 30
  // its status residual (measured - modelled, less the group's weighted mean) stands out; every
  // output epoch comes once, in time order, right after its solution, with the session's epoch and
  // arcs, and every group's residuals sum to 0 with weights 1 / sigma^2.
  // G24 lost for [40, 50) and every satellite for [70, 80): arcs end and new ones start, so the
  // window's arc indices are not the session's.
  Prepared p;
  p.s.build(100, [](int e, int i) { return !(i == 5 && e >= 40 && e < 50) && !(e >= 70 && e < 80); });
  const rtk::RtkOptions o = test_support::addPhaseErrorAndRunForward(p, 30);
  GssmOptions go = floatOptions();
  rtk::ArcStartValues init;
  for (const rtk::BiasRecord& b : p.forward.biases) init.offer(b);
  std::vector<rtk::CombinedEpoch> out;
  std::vector<GssmEpochStatus> seen;
  SlidingWindowSolver w(o, go, p.s.store, p.arcs, 10, std::move(init), [&](const rtk::CombinedEpoch& c) { out.push_back(c); });
  w.setStatusSink([&](const GssmEpochStatus& e) {
    ASSERT_NE(e.store, nullptr);
    EXPECT_EQ(out.size(), seen.size() + 1);  // right after its solution
    seen.push_back(e);
    // The records it indexes are the window's copies (valid during the call only): checked here.
    for (std::size_t j = 0; j < e.sds.size(); ++j) {
      ASSERT_LT(e.sds[j].storeSat, e.store->sats.size());
      const rtk::SatelliteRecord& local = e.store->sats[e.sds[j].storeSat];
      const rtk::SatelliteRecord& session = p.s.store.begin(e.storeEpoch)[j / 2];
      EXPECT_EQ(local.sat, session.sat);
      EXPECT_EQ(e.sds[j].arc, session.slot[e.sds[j].slot].arcId);  // the session's arc, not the window's index
    }
  });
  for (std::size_t i = 0; i < p.forward.epochs.size(); ++i) w.addEpoch(p.forward, i);
  w.finish();
  ASSERT_EQ(seen.size(), out.size());
  ASSERT_EQ(seen.size(), 90u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    const std::size_t k = seen[i].storeEpoch;
    EXPECT_EQ(k, i < 70 ? i : i + 10);
    EXPECT_EQ(seen[i].epoch.time, out[i].time);
    ASSERT_EQ(seen[i].sds.size(), std::size_t(p.s.store.epochs[k].numSats) * 2);
    double sum[2] = {0, 0}, injectedResidual = 0, largestOther = 0;
    for (std::size_t j = 0; j < seen[i].sds.size(); ++j) {
      const GssmSdStatus& sd = seen[i].sds[j];
      const rtk::SatelliteRecord& session = p.s.store.begin(k)[j / 2];
      EXPECT_EQ(sd.phaseUsed, 1);
      EXPECT_EQ(sd.codeUsed, 1);
      EXPECT_TRUE(sd.hasRef);
      sum[sd.slot] += sd.phaseResidual_m / (sd.phaseSigma_m * sd.phaseSigma_m);
      const bool injected = k == 30 && sd.slot == 0 && session.sat.prn == 7;
      if (injected) {
        injectedResidual = sd.phaseResidual_m;
      } else if (k == 30 && sd.slot == 0) {
        largestOther = std::max(largestOther, double(std::fabs(sd.phaseResidual_m)));
      } else if (k < 20 || k > 40) {
        EXPECT_LT(std::fabs(sd.phaseResidual_m), 1e-3) << k;
      }
    }
    if (k == 30) {
      EXPECT_GT(injectedResidual, 0.005);
      EXPECT_GT(injectedResidual, 1.5 * largestOther);
    }
    for (double x : sum) EXPECT_LT(std::fabs(x), 1e-3 / (0.003 * 0.003)) << k;
  }
}

TEST(SlidingWindowSolver, ShortWindowFixesTheTrueIntegersWithBoundedState) {
  // 10 epochs, white noise as modelled (no covariance inflation, as the global solver's AR test).
  GssmOptions go;
  go.arCovarianceScale = 1.0;
  std::size_t unknowns[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    Prepared p;
    prepare(p, run == 0 ? 150 : 400, true, 0.3, 0.002);
    WindowReport r;
    const std::vector<rtk::CombinedEpoch> sol =
        SlidingWindowSolver::solve(filterOptions(), go, p.s.store, p.forward, p.arcs, 10, &r);
    ASSERT_EQ(sol.size(), std::size_t(run == 0 ? 140 : 390));
    std::size_t fixed = 0;
    double sumFloat2 = 0;
    std::size_t floats = 0;
    for (const rtk::CombinedEpoch& c : sol) {
      const double err = (c.position_m - p.s.rover).norm();
      EXPECT_TRUE(std::isfinite(err));
      if (c.status == rtk::EpochStatus::Fixed) {
        ++fixed;
        EXPECT_LT(err, 0.01);  // no wrong fix
        EXPECT_LT(std::sqrt(c.covariance_m2.trace()), go.windowMaxFixedPositionSigma_m);
      } else {
        sumFloat2 += err * err;
        ++floats;
      }
    }
    // A fixed-lag smoother fixes once the float (its prior: the whole past) has converged: here
    // after ~48 s, and again ~40 s after the hole of every satellite at [70, 80) (new arcs); the
    // global graph, which sees the whole session, fixes all 140 (GssmSolver test).
    EXPECT_GT(double(fixed), (run == 0 ? 0.3 : 0.6) * double(sol.size())) << "run " << run;
    if (floats) {
      EXPECT_LT(std::sqrt(sumFloat2 / double(floats)), 0.5);
    }
    EXPECT_GT(r.arcsFixed, 0u);
    EXPECT_LE(r.maxUnknowns, 3u * 10u + r.maxActiveArcs);
    unknowns[run] = r.maxUnknowns + r.maxPriorDimension + r.maxActiveArcs;
  }
  // State of the window: the same for 150 and 400 epochs.
  EXPECT_EQ(unknowns[0], unknowns[1]);
}

TEST(SlidingWindowSolver, ShortFloatWindowIsAtLeastAsGoodAsTheForwardFilter) {
  // Float only (no AR anywhere): the smoother with 9 epochs of lag against the filter.
  Prepared p;
  rtk::RtkOptions o = filterOptions();
  o.arMode = rtk::ArMode::Off;
  p.s.codeNoise_m = 0.5;
  p.s.phaseNoise_m = 0.003;
  p.s.build(120, [](int e, int i) { return !(i == 5 && e >= 40 && e < 50); });
  rtk::SlipDetector d(o);
  p.arcs = d.run(p.s.store);
  p.forward = rtk::runPass(o, p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
  const std::vector<rtk::CombinedEpoch> sol = SlidingWindowSolver::solve(o, floatOptions(), p.s.store, p.forward, p.arcs, 10);
  ASSERT_EQ(sol.size(), p.forward.epochs.size());
  double win2 = 0, fwd2 = 0;
  for (std::size_t k = 0; k < sol.size(); ++k) {
    win2 += (sol[k].position_m - p.s.rover).squaredNorm();
    fwd2 += (p.forward.epochs[k].floatPosition() - p.s.rover).squaredNorm();
  }
  EXPECT_LE(win2, fwd2);
}

namespace {
/** Epochs with 3-D error above 10 cm labelled fixed; the 3-D RMS of all. */
struct Errors {
  std::size_t fixed = 0, wrong = 0;
  double rms_m = 0;
};
Errors errorsOf(const std::vector<rtk::CombinedEpoch>& sol, const Eigen::Vector3d& truth) {
  Errors r;
  for (const rtk::CombinedEpoch& c : sol) {
    const double err = (c.position_m - truth).norm();
    r.rms_m += err * err;
    if (c.status != rtk::EpochStatus::Fixed) continue;
    ++r.fixed;
    r.wrong += err > 0.1;
  }
  r.rms_m = std::sqrt(r.rms_m / double(std::max<std::size_t>(1, sol.size())));
  return r;
}
}  // namespace

namespace {

/** G11 slips by `cycles` on L1 and L2 at epoch 80 without LLI, and the slip detector's GF and MW
 *  tests are off (a same-cycle slip is invisible to MW; the session has no Doppler): one arc per
 *  satellite-slot for the whole session. Runs the window (10 epochs) on it. */
struct UndetectedSlip {
  static constexpr int kSlipEpoch = 80;
  Prepared p;
  rtk::RtkOptions o = filterOptions();
  GssmOptions go;
  WindowReport report;
  std::vector<rtk::CombinedEpoch> sol;

  explicit UndetectedSlip(double cycles, double fixedSplitMinStep_m) {
    o.slipGeometryFree_m = 0;
    o.slipGfWindow_epochs = 0;  // (the session's windowed GF would see it: the stream has no such test)
    o.slipMelbourneWubbena_cyc = 0;
    o.phaseGateSigmas = 0;  // the filter's sigma gate would reject the slipped phase: the window must find it
    p.s.codeNoise_m = 0.3;
    p.s.phaseNoise_m = 0.002;
    p.s.build(160, [](int, int) { return true; });
    for (std::size_t e = kSlipEpoch; e < p.s.store.size(); ++e)
      for (rtk::SatelliteRecord* r = p.s.store.sats.data() + p.s.store.epochs[e].firstSat;
           r != p.s.store.sats.data() + p.s.store.epochs[e].firstSat + p.s.store.epochs[e].numSats; ++r)
        if (r->sat.prn == 11)
          for (int k = 0; k < 2; ++k) r->slot[k].roverPhase_cyc += cycles;
    p.arcs = rtk::SlipDetector(o).run(p.s.store);
    p.forward = rtk::runPass(o, p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
    go.arCovarianceScale = 1.0;  // white synthetic noise
    go.windowFixedSplitMinStep_m = fixedSplitMinStep_m;
    sol = SlidingWindowSolver::solve(o, go, p.s.store, p.forward, p.arcs, 10, &report);
  }
  Errors after() const { return errorsOf({sol.begin() + kSlipEpoch, sol.end()}, p.s.rover); }
};

}  // namespace

TEST(SlidingWindowSolver, SplitsAnArcAtAnUndetectedSlipAfterItsFix) {
  // The window has fixed G11's arcs by then; the later residuals of both step by 4 cycles and must
  // end them there, with new arcs for the rest.
  const UndetectedSlip x(4.0, GssmOptions().windowFixedSplitMinStep_m);
  ASSERT_EQ(x.p.arcs.size(), 14u);  // undetected
  ASSERT_EQ(x.sol.size(), 160u);
  EXPECT_EQ(x.report.arcSplits, 2u);  // G11 L1 and L2, once
  const Errors all = errorsOf(x.sol, x.p.s.rover);
  EXPECT_EQ(all.wrong, 0u);
  EXPECT_LT(all.rms_m, 0.1);
  EXPECT_GT(x.after().fixed, 60u);
  EXPECT_LT(x.after().rms_m, 0.02);
  // Clean data: no split.
  Prepared clean;
  clean.s.codeNoise_m = 0.3;
  clean.s.phaseNoise_m = 0.002;
  clean.s.build(160, [](int, int) { return true; });
  clean.arcs = rtk::SlipDetector(x.o).run(clean.s.store);
  clean.forward = rtk::runPass(x.o, clean.s.store, clean.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
  WindowReport rc;
  SlidingWindowSolver::solve(x.o, x.go, clean.s.store, clean.forward, clean.arcs, 10, &rc);
  EXPECT_EQ(rc.arcSplits, 0u);
}

TEST(SlidingWindowSolver, SplitsAFixedArcAtAOneCycleSlipBelowTheFloatArcsStep) {
  // 1 cycle on L1 and L2 (0.19 / 0.24 m, below splitMinStep_m = 0.3): a fixed arc's step counts
  // from windowFixedSplitMinStep_m (static-24h's G20 slip: 4679 float epochs without it). At the
  // float arcs' 0.3 m the arcs keep the slip and the epochs after it lose their fix.
  const UndetectedSlip fixedRule(1.0, GssmOptions().windowFixedSplitMinStep_m);
  EXPECT_EQ(fixedRule.report.arcSplits, 2u);
  EXPECT_EQ(fixedRule.after().wrong, 0u);
  EXPECT_GT(fixedRule.after().fixed, 60u);
  EXPECT_LT(fixedRule.after().rms_m, 0.02);
  const UndetectedSlip asFloat(1.0, GssmOptions().splitMinStep_m);
  EXPECT_EQ(asFloat.report.arcSplits, 0u);
  EXPECT_LT(asFloat.after().fixed, fixedRule.after().fixed);
}

TEST(SlidingWindowSolver, UsesGlonassAsFloatUnlessGlonassAr) {
  // G+R (4 GLONASS satellites on their own FDMA wavelengths): the GLONASS arcs are in the window's
  // graph either way; without rtk.glonass_ar they stay float and out of Q=1 (else 12 fixed GPS DDs
  // of 18 phase DDs would miss min_fixed_dd_fraction), with it they fix too.
  std::size_t arcsFixed[2] = {0, 0};
  for (int ar = 0; ar < 2; ++ar) {
    Prepared p;
    rtk::RtkOptions o = filterOptions();
    o.systems |= gnss::systemBit(gnss::GnssSystem::GLONASS);
    o.glonassAr = ar == 1;
    p.s.codeNoise_m = 0.3;
    p.s.phaseNoise_m = 0.002;
    test_support::addGlonassSatellites(p.s);
    p.s.build(150, [](int, int) { return true; });
    test_support::makeGlonass(p.s);
    p.arcs = rtk::SlipDetector(o).run(p.s.store);
    p.forward = rtk::runPass(o, p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
    GssmOptions go;
    go.arCovarianceScale = 1.0;
    WindowReport r;
    const std::vector<rtk::CombinedEpoch> sol = SlidingWindowSolver::solve(o, go, p.s.store, p.forward, p.arcs, 10, &r);
    ASSERT_EQ(sol.size(), 150u);
    EXPECT_EQ(r.maxActiveArcs, 22u) << "glonass_ar " << ar;  // (7 GPS + 4 GLONASS) x 2 slots
    const Errors e = errorsOf(sol, p.s.rover);
    EXPECT_EQ(e.wrong, 0u);
    EXPECT_GT(double(e.fixed), 0.5 * double(sol.size())) << "glonass_ar " << ar;
    arcsFixed[ar] = r.arcsFixed;
  }
  EXPECT_GE(arcsFixed[1], arcsFixed[0] + 6u);  // GLONASS: 8 arcs less the pivots of L1 and L2
}

TEST(SlidingWindowSolver, RejectsAWindowShorterThanThree) {
  Prepared p;
  prepare(p, 10, false, 0.3, 0.002);
  EXPECT_THROW(SlidingWindowSolver(filterOptions(), GssmOptions{}, p.s.store, p.arcs, 2, {}, {}), std::invalid_argument);
}

TEST(SlidingWindowSolver, CorrelatedPhaseNoiseAt10HzWidensTheOutputSigmas) {
  // As the global graph's test (GssmSolver.CorrelatedPhaseNoiseAt10HzWidensTheOutputSigmas): a
  // 10 Hz static session (30 s), rover phase noise 5 mm white or AR(1) with lag-1 correlation 0.95;
  // with correlation_time = 1 s each epoch's output covariance grows by the long-run factor of the
  // window's residuals (its own and their pairs with the window's later epochs, pooled with the
  // epochs output in the 5 s before it), the white session's hardly; positions are the same.
  for (const int window : {10, 30})
    for (const double rho : {0.95, 0.0}) {
      Prepared p;
      p.s.interval_s = 0.1;
      p.s.phaseNoiseCorrelation = rho;
      prepare(p, 300, false, 0.3, 0.005);
      std::vector<rtk::CombinedEpoch> sol[2];
      for (const double correlationTime_s : {1.0, 0.0}) {
        GssmOptions go;
        go.correlationTime_s = correlationTime_s;
        sol[correlationTime_s > 0 ? 0 : 1] = SlidingWindowSolver::solve(filterOptions(), go, p.s.store, p.forward, p.arcs, window);
      }
      const double ratio = test_support::meanCovarianceRatio(sol[0], sol[1]);
      // Measured: 2.56 / 2.62 correlated (windows 10 / 30), 1.000 white (1.000 for both before).
      if (rho > 0) {
        EXPECT_GT(ratio, 2.0) << "window " << window;
      } else {
        EXPECT_LT(ratio, 1.3) << "window " << window;
      }
    }
}
