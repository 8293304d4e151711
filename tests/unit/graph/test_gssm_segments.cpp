// The global GSSM in overlapping segments (gssm_segments.h): the plan covers every epoch once with
// its overlaps clipped to the session; one segment is exactly GssmSolver; a segmented synthetic
// session, its segments handed over during the forward pass, gives every epoch once, in time
// order, at the whole graph's solution (fixed, true integers), with the segments' reports added
// up, and the same output for any number of worker threads; a solver dropped before finish()
// (an error in the pass) ends its workers.
#include <gss/graph/gssm_segments.h>
#include <gss/graph/gssm_solver.h>
#include <gss/rtk/rtk_processor.h>
#include <gss/rtk/slip_detector.h>

#include <gtest/gtest.h>

#include "../rtk/synthetic_session.h"
#include "synthetic_filter_options.h"

using namespace gss;
using gss::rtk::test::SyntheticSession;

namespace {

rtk::RtkOptions filterOptions() { return graph::test_support::syntheticSessionFilterOptions(); }

struct Session {
  SyntheticSession s = SyntheticSession::standard();
  std::vector<rtk::ArcInfo> arcs;
  rtk::FilterTrajectory forward;
  explicit Session(int epochs) {
    s.codeNoise_m = 0.3;
    s.phaseNoise_m = 0.002;
    // G24 (index 5) lost for [140, 150): its second arc starts in the second segment's overlap.
    s.build(epochs, [](int e, int i) { return !(i == 5 && e >= 140 && e < 150); });
    rtk::SlipDetector d(filterOptions());
    arcs = d.run(s.store);
    forward = rtk::runPass(filterOptions(), s.store, arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
  }
};

/** The forward pass of `ss` with the segments handed over as it goes, then finish(). */
std::vector<rtk::CombinedEpoch> solveSegmented(const Session& ss, const graph::GssmOptions& go, graph::GssmReport& report) {
  graph::SegmentedGssmSolver solver(filterOptions(), go, ss.s.store, ss.arcs);
  const rtk::FilterTrajectory t =
      rtk::runPass(filterOptions(), ss.s.store, ss.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph,
                   [&solver](const rtk::FilterTrajectory& soFar, const rtk::TrajectoryEpoch&) { solver.epochDone(soFar); });
  std::vector<rtk::CombinedEpoch> out = solver.finish(t);
  report = solver.report();
  return out;
}

graph::GssmOptions whiteNoiseOptions() {
  graph::GssmOptions go;
  go.arCovarianceScale = 1.0;  // white synthetic noise, exactly as modelled (see test_gssm_builder.cpp)
  return go;
}

}  // namespace

TEST(GssmSegments, PlanCoversEveryEpochOnceWithClippedOverlaps) {
  for (std::size_t n : {1u, 9u, 10u, 11u, 25u, 99u, 1000u, 86401u})
    for (std::size_t seg : {0u, 10u, 7200u})
      for (std::size_t overlap : {0u, 3u, 600u}) {
        const std::vector<graph::GssmSegment> plan = graph::planGssmSegments(n, seg, overlap);
        ASSERT_FALSE(plan.empty());
        if (seg == 0 || n <= seg) {
          ASSERT_EQ(plan.size(), 1u);
          EXPECT_EQ(plan[0].begin, 0u);
          EXPECT_EQ(plan[0].end, n);
        }
        EXPECT_EQ(plan.front().outBegin, 0u);
        EXPECT_EQ(plan.back().outEnd, n);
        for (std::size_t k = 0; k < plan.size(); ++k) {
          const graph::GssmSegment& s = plan[k];
          if (k > 0) {
            EXPECT_EQ(s.outBegin, plan[k - 1].outEnd) << n << " " << seg << " " << k;
          }
          EXPECT_LT(s.outBegin, s.outEnd);
          if (seg > 0) {
            EXPECT_LE(s.outEnd - s.outBegin, seg);
          }
          EXPECT_EQ(s.begin, s.outBegin - std::min(s.outBegin, overlap));
          EXPECT_EQ(s.end, std::min(n, s.outEnd + overlap));
        }
      }
  const std::vector<graph::GssmSegment> p = graph::planGssmSegments(25, 10, 3);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1].begin, 5u);
  EXPECT_EQ(p[1].outBegin, 8u);
  EXPECT_EQ(p[1].outEnd, 16u);
  EXPECT_EQ(p[1].end, 19u);
}

TEST(SegmentedGssmSolver, OneSegmentIsTheGlobalSolver) {
  Session ss(120);
  graph::GssmOptions go = whiteNoiseOptions();
  go.segmentEpochs = 120;  // not more positions than that: one graph
  graph::GssmSolver whole(filterOptions(), go, ss.s.store);
  const std::vector<rtk::CombinedEpoch> a = whole.solve(ss.forward, ss.arcs);
  graph::GssmReport r;
  const std::vector<rtk::CombinedEpoch> b = solveSegmented(ss, go, r);
  ASSERT_EQ(a.size(), 120u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(b[k].time, a[k].time);
    EXPECT_EQ(b[k].position_m, a[k].position_m);
    EXPECT_EQ(b[k].covariance_m2, a[k].covariance_m2);
    EXPECT_EQ(b[k].status, a[k].status);
  }
  EXPECT_EQ(r.segments, 1u);
  EXPECT_EQ(r.solves, whole.report().solves);
}

TEST(SegmentedGssmSolver, SegmentsGiveEveryEpochOnceAtTheWholeSolution) {
  Session ss(400);
  graph::GssmOptions go = whiteNoiseOptions();
  graph::GssmSolver whole(filterOptions(), go, ss.s.store);
  const std::vector<rtk::CombinedEpoch> a = whole.solve(ss.forward, ss.arcs);
  go.segmentEpochs = 130;  // 4 output ranges of 100, graphs of up to 100 + 2 x 40
  go.segmentOverlapEpochs = 40;
  graph::GssmReport r;
  const std::vector<rtk::CombinedEpoch> b = solveSegmented(ss, go, r);
  ASSERT_EQ(a.size(), 400u);
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(r.segments, 4u);
  EXPECT_EQ(r.positions, 4u * 100 + 6 * 40);  // each graph's positions, overlaps included
  EXPECT_LE(r.largestUnknowns, 180u * 3 + 50);
  EXPECT_GT(r.solves, whole.report().solves);
  int fixed = 0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    EXPECT_EQ(b[k].time, a[k].time) << k;  // the same epochs, each once, in order
    EXPECT_LT((b[k].position_m - a[k].position_m).norm(), 0.003) << k;
    EXPECT_LT((b[k].position_m - ss.s.rover).norm(), 0.01) << k;
    fixed += b[k].status == rtk::EpochStatus::Fixed;
  }
  EXPECT_EQ(fixed, 400);
  EXPECT_EQ(r.fixedEpochs, 4u * 100 + 6 * 40);
}

TEST(SegmentedGssmSolver, TheOutputIsTheSameForAnyNumberOfWorkers) {
  Session ss(300);
  graph::GssmOptions go = whiteNoiseOptions();
  go.segmentEpochs = 50;  // 6 segments
  go.segmentOverlapEpochs = 30;
  graph::GssmReport r1, r3;
  go.segmentThreads = 1;
  const std::vector<rtk::CombinedEpoch> a = solveSegmented(ss, go, r1);
  go.segmentThreads = 3;
  const std::vector<rtk::CombinedEpoch> b = solveSegmented(ss, go, r3);
  ASSERT_EQ(a.size(), 300u);
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(r1.segments, 6u);
  EXPECT_EQ(r3.segments, 6u);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(b[k].position_m, a[k].position_m) << k;
    EXPECT_EQ(b[k].covariance_m2, a[k].covariance_m2) << k;
    EXPECT_EQ(b[k].status, a[k].status) << k;
  }
}

TEST(SegmentedGssmSolver, TheStatusOfEveryEpochComesOnceInTimeOrderFromItsOwnSegment) {
  // --sat-status with segments: each segment's statuses are held until finish(), then those of its
  // output range are passed on, so every epoch's comes once, in order, with the epoch written.
  Session ss(400);
  graph::GssmOptions go = whiteNoiseOptions();
  go.segmentEpochs = 130;
  go.segmentOverlapEpochs = 40;
  go.segmentThreads = 2;
  graph::SegmentedGssmSolver solver(filterOptions(), go, ss.s.store, ss.arcs);
  std::vector<graph::GssmEpochStatus> seen;
  solver.setStatusSink([&](const graph::GssmEpochStatus& e) { seen.push_back(e); });
  const rtk::FilterTrajectory t =
      rtk::runPass(filterOptions(), ss.s.store, ss.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph,
                   [&solver](const rtk::FilterTrajectory& soFar, const rtk::TrajectoryEpoch&) { solver.epochDone(soFar); });
  const std::vector<rtk::CombinedEpoch> out = solver.finish(t);
  EXPECT_EQ(solver.numSegments(), 4u);
  ASSERT_EQ(seen.size(), out.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(seen[k].storeEpoch, k);
    EXPECT_EQ(seen[k].epoch.time, out[k].time) << k;
    EXPECT_EQ(seen[k].epoch.position_m, out[k].position_m) << k;
    EXPECT_EQ(seen[k].sds.size(), std::size_t(ss.s.store.epochs[k].numSats) * 2) << k;
  }
}

TEST(SegmentedGssmSolver, DroppedBeforeFinishEndsItsWorkers) {
  Session ss(300);
  graph::GssmOptions go = whiteNoiseOptions();
  go.segmentEpochs = 50;
  go.segmentOverlapEpochs = 30;
  go.segmentThreads = 2;
  {
    graph::SegmentedGssmSolver solver(filterOptions(), go, ss.s.store, ss.arcs);
    rtk::FilterTrajectory part = ss.forward.slice(0, 200);  // the pass stops here (an error)
    for (std::size_t n = 1; n <= part.epochs.size(); ++n) solver.epochDone(ss.forward.slice(0, n));
    EXPECT_EQ(solver.numSegments(), 6u);
  }  // no hang, no crash: the segments in hand end, the queued ones are dropped
  SUCCEED();
}
