// The streaming gss-window (WindowStream: slip detection, filter steps and window slides on a
// rolling store, a block of epochs at a time) against the batch window fed the same session
// (SlidingWindowSolver::solve on the whole store, arcs and forward pass): the same float solution
// for blocks of 1 and 37 (it depends on neither the arcs' start values nor the gauge, the causal
// substitutes), the same epochs out, and with AR the true integers; the store stays a bounded span
// while the indices run on.
#include <gss/graph/gssm_window.h>
#include <gss/graph/gssm_window_stream.h>
#include <gss/rtk/rtk_processor.h>
#include <gss/rtk/slip_detector.h>

#include <gtest/gtest.h>

#include "../rtk/synthetic_session.h"
#include "synthetic_filter_options.h"

using namespace gss;
using namespace gss::graph;
using gss::rtk::test::SyntheticSession;

namespace {

rtk::RtkOptions filterOptions() { return test_support::syntheticSessionFilterOptions(); }

/** G24 (index 5) lost for [40, 50), G28 (index 6) for [100, 130) (a new arc each), every
 *  satellite for [170, 180) (new arcs, no solution). */
SyntheticSession session(int epochs) {
  SyntheticSession s = SyntheticSession::standard();
  s.codeNoise_m = 0.3;
  s.phaseNoise_m = 0.002;
  s.build(epochs, [](int e, int i) {
    return !(i == 5 && e >= 40 && e < 50) && !(i == 6 && e >= 100 && e < 130) && !(e >= 170 && e < 180);
  });
  return s;
}

std::vector<rtk::CombinedEpoch> batchWindow(SyntheticSession s, const rtk::RtkOptions& o, const GssmOptions& go, int N,
                                            WindowReport* r) {
  rtk::SlipDetector d(o);
  const std::vector<rtk::ArcInfo> arcs = d.run(s.store);
  const rtk::FilterTrajectory forward = rtk::runPass(o, s.store, arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
  return SlidingWindowSolver::solve(o, go, s.store, forward, arcs, N, r);
}

/** The session appended epoch by epoch, processed every `block` epochs (as gssrtk: 64). */
std::vector<rtk::CombinedEpoch> streamWindow(const SyntheticSession& s, const rtk::RtkOptions& o, const GssmOptions& go,
                                             int N, std::size_t block, WindowReport* r, std::size_t* maxHeld) {
  rtk::MeasurementStore store;
  store.basePosition_m = s.store.basePosition_m;
  store.numFrequencies = s.store.numFrequencies;
  std::vector<rtk::CombinedEpoch> out;
  WindowStream stream(o, go, store, N, [&](const rtk::CombinedEpoch& c) { out.push_back(c); });
  *maxHeld = 0;
  for (std::size_t e = 0; e < s.store.size(); ++e) {
    store.append(s.store.epoch(e), s.store.begin(e), s.store.end(e));
    if ((e + 1) % block == 0) stream.process();
    *maxHeld = std::max(*maxHeld, store.epochs.size());
    EXPECT_EQ(store.size(), e + 1);
  }
  stream.finish();
  *r = stream.report();
  return out;
}

}  // namespace

TEST(WindowStream, FloatSolutionEqualsTheBatchWindowWithABoundedStore) {
  const SyntheticSession s = session(400);
  GssmOptions go;
  go.ambiguityResolution = false;
  go.reweightPasses = 0;
  go.postfitSigmaFactor = 0;
  rtk::RtkOptions o = filterOptions();
  o.arMode = rtk::ArMode::Off;
  const int N = 10;
  WindowReport rb;
  const std::vector<rtk::CombinedEpoch> b = batchWindow(s, o, go, N, &rb);
  for (const std::size_t block : {std::size_t(1), std::size_t(37)}) {
    WindowReport rs;
    std::size_t maxHeld = 0;
    const std::vector<rtk::CombinedEpoch> w = streamWindow(s, o, go, N, block, &rs, &maxHeld);
    ASSERT_EQ(w.size(), b.size());
    ASSERT_EQ(w.size(), 390u);  // every epoch with a solution
    double worst = 0, worstCov = 0;
    for (std::size_t k = 0; k < w.size(); ++k) {
      ASSERT_EQ(w[k].time - b[k].time, 0.0) << k;
      EXPECT_EQ(w[k].status, b[k].status) << k;
      worst = std::max(worst, (w[k].position_m - b[k].position_m).norm());
      worstCov = std::max(worstCov, (w[k].covariance_m2 - b[k].covariance_m2).norm() / b[k].covariance_m2.norm());
    }
    std::printf("stream (blocks of %zu) vs batch float window: worst position difference %.2e m, covariance %.2e "
                "relative; store at most %zu epochs of 400\n", block, worst, worstCov, maxHeld);
    EXPECT_LT(worst, 1e-4);
    EXPECT_LT(worstCov, 1e-3);
    // The window's span (N epochs, 10 more across the hole without solutions), a block and the
    // compaction's slack.
    EXPECT_LE(maxHeld, 2 * (std::size_t(N + 10) + block) + 64);
    EXPECT_EQ(rs.marginalisations, rb.marginalisations);
    EXPECT_EQ(rs.maxActiveArcs, rb.maxActiveArcs);
  }
}

TEST(WindowStream, FixesTheTrueIntegersAsTheBatchWindow) {
  const SyntheticSession s = session(400);
  GssmOptions go;
  go.arCovarianceScale = 1.0;  // white noise as modelled (as the window's own AR test)
  const int N = 10;
  WindowReport rb, rs;
  std::size_t maxHeld = 0;
  const std::vector<rtk::CombinedEpoch> b = batchWindow(s, filterOptions(), go, N, &rb);
  const std::vector<rtk::CombinedEpoch> w = streamWindow(s, filterOptions(), go, N, 64, &rs, &maxHeld);
  ASSERT_EQ(w.size(), b.size());
  std::size_t fixedB = 0, fixedW = 0, same = 0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    fixedB += b[k].status == rtk::EpochStatus::Fixed;
    fixedW += w[k].status == rtk::EpochStatus::Fixed;
    same += w[k].status == b[k].status;
    if (w[k].status == rtk::EpochStatus::Fixed) {
      EXPECT_LT((w[k].position_m - s.rover).norm(), 0.01) << k;  // no wrong fix
    }
  }
  std::printf("fixed epochs: batch window %zu, stream %zu of %zu; same status %zu\n", fixedB, fixedW, w.size(), same);
  EXPECT_GT(double(fixedW), 0.9 * double(fixedB));
  EXPECT_GT(double(same), 0.9 * double(w.size()));
}
