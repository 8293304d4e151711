// GSSM builder and solver on synthetic sessions (tests/unit/rtk/synthetic_session.h): gauge (one
// pivot per connected component, H positive definite), float solution, AR in the graph recovering
// the true DD integers, epoch labels (and their fixed-DD residual test), and the post-fit test; the
// code group edge's Jacobian.
#include <gss/gnss/geodesy.h>
#include <gss/graph/gssm_builder.h>
#include <gss/graph/gssm_fixed_test.h>
#include <gss/graph/gssm_solver.h>
#include <gss/graph/normal_equations.h>
#include <gss/graph/sparse_cholesky.h>
#include <gss/rtk/rtk_processor.h>
#include <gss/rtk/slip_detector.h>

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include <Eigen/Cholesky>

#include "../rtk/synthetic_session.h"
#include "synthetic_filter_options.h"
#include "covariance_ratio.h"
#include "glonass_session.h"

using namespace gss;
using gss::rtk::test::SyntheticSession;
using namespace gss::graph::test_support;

namespace {

rtk::RtkOptions filterOptions() { return graph::test_support::syntheticSessionFilterOptions(); }

struct Prepared {
  SyntheticSession s = SyntheticSession::standard();
  std::vector<rtk::ArcInfo> arcs;
  rtk::FilterTrajectory forward;
};

/** G24 (index 5) is lost for epochs [40, 50): its second arc starts at 50. With `holeForAll` every
 *  satellite is lost for [70, 80) (a gap longer than maxOutage: new arcs, a second gauge component).
 *  With `glonass` four GLONASS satellites are added (kGlonass), R02 lost for [20, 30). */
void prepare(Prepared& p, int epochs, bool holeForAll, double codeNoise_m = 0.3, double phaseNoise_m = 0.002,
             const rtk::RtkOptions& o = filterOptions(), bool glonass = false) {
  p.s.codeNoise_m = codeNoise_m;
  p.s.phaseNoise_m = phaseNoise_m;
  if (glonass) addGlonassSatellites(p.s);
  // With GLONASS, its highest satellite (R02, index 7) is lost for [20, 30): the GLONASS groups
  // change reference there (a float arc absorbs a wrong wavelength only under one reference).
  p.s.build(epochs, [&](int e, int i) {
    return !(i == 5 && e >= 40 && e < 50) && !(holeForAll && e >= 70 && e < 80) &&
           !(glonass && i == 7 && e >= 20 && e < 30);
  });
  if (glonass) makeGlonass(p.s);
  rtk::SlipDetector d(o);
  p.arcs = d.run(p.s.store);
  p.forward = rtk::runPass(o, p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
}

/** The graph of `p`'s initial state under `go`, gauge set (the graph reads `p`'s store). */
graph::GssmState buildInitialGraph(const Prepared& p, const graph::GssmOptions& go, graph::GssmGraph& g) {
  graph::GssmBuilder b(filterOptions(), go, p.s.store);
  graph::GssmState st = b.initialState(p.forward, p.arcs);
  b.updateGauge(st);
  b.build(st, g);
  return st;
}

/** Excludes every SD (phase, code, Doppler) of positions [from, to), as the post-fit test might. */
void excludeEverySd(const Prepared& p, graph::GssmState& st, std::size_t from, std::size_t to) {
  for (std::size_t k = from; k < to; ++k) {
    const rtk::EpochRecord& rec = p.s.store.epochs[st.storeEpochs[k]];
    for (std::size_t r = rec.firstSat; r < rec.firstSat + rec.numSats; ++r)
      for (int f = 0; f < rtk::kMaxFreqSlots; ++f) st.excluded[st.excludedIndex(r, f)] = 7;  // bits 1 | 2 | 4
  }
}

/** Checks every held-vs-anchor integer against the truth; returns how many fixed arcs were checked. */
int checkFixedIntegers(const Prepared& p, const graph::GssmState& st) {
  int n = 0;
  for (std::size_t a = 1; a < st.numArcs(); ++a) {
    if (st.role[a] != graph::ArcRole::Fixed) continue;
    const rtk::ArcInfo& arc = p.arcs[a - 1];
    const rtk::ArcInfo& anchor = p.arcs[st.anchor[a] - 1];
    const double dd = st.ambiguity_cyc[a] - st.ambiguity_cyc[st.anchor[a]];
    EXPECT_NEAR(dd, std::round(dd), 1e-9);
    EXPECT_EQ(std::lround(dd), -p.s.ddInteger(anchor.sat.prn, arc.sat.prn, arc.slot))
        << arc.sat.toString() << " vs anchor " << anchor.sat.toString() << " slot " << int(arc.slot);
    ++n;
  }
  return n;
}

}  // namespace

TEST(GssmBuilder, OnePivotPerComponentAndPositiveDefiniteNormalMatrix) {
  Prepared p;
  prepare(p, 100, true);
  const graph::GssmOptions go;
  graph::GssmBuilder b(filterOptions(), go, p.s.store);
  graph::GssmState st = b.initialState(p.forward, p.arcs);
  EXPECT_EQ(st.positions_m.size(), 90u);  // 10 epochs without satellites
  const std::size_t components = b.updateGauge(st);
  // Two slots x two time blocks (the 10 s hole for all satellites cuts every arc).
  EXPECT_EQ(components, 4u);
  std::map<uint32_t, int> pivotsPerAnchor;
  for (std::size_t a = 1; a < st.numArcs(); ++a) {
    if (st.role[a] == graph::ArcRole::Unused) continue;
    ASSERT_NE(st.anchor[a], 0u);
    EXPECT_EQ(st.role[st.anchor[a]], graph::ArcRole::Pivot);
    // Same slot and time block as the anchor; the pivot is the longest arc of its component.
    EXPECT_EQ(p.arcs[a - 1].slot, p.arcs[st.anchor[a] - 1].slot);
    EXPECT_LE(st.arcEpochs[a], st.arcEpochs[st.anchor[a]]);
    if (st.role[a] == graph::ArcRole::Pivot) ++pivotsPerAnchor[uint32_t(a)];
  }
  EXPECT_EQ(pivotsPerAnchor.size(), components);
  graph::GssmGraph g;
  b.build(st, g);
  EXPECT_EQ(g.positions.size(), 90u);
  // Per position: one phase and one code group per slot.
  EXPECT_EQ(g.groups.size(), 90u * 4u);
  graph::NormalEquations ne(g.graph);
  ne.assemble();
  graph::SparseCholesky chol;
  chol.analyze(ne.hessian());
  EXPECT_TRUE(chol.factorize(ne.hessian()));
  // Without the pivots, the SD ambiguities of a component are not observable: H is singular.
  for (std::size_t a = 1; a < st.numArcs(); ++a)
    if (st.role[a] == graph::ArcRole::Pivot) st.role[a] = graph::ArcRole::Free;
  graph::GssmOptions noPrior;
  noPrior.positionPriorSigma_m = 0;
  graph::GssmBuilder b2(filterOptions(), noPrior, p.s.store);
  graph::GssmGraph g2;
  b2.build(st, g2);
  graph::NormalEquations ne2(g2.graph);
  ne2.assemble();
  graph::SparseCholesky chol2;
  chol2.analyze(ne2.hessian());
  EXPECT_FALSE(chol2.factorize(ne2.hessian()));
}

TEST(GssmBuilder, MotionChainBridgesGapsUpToMaxMotionGap) {
  Prepared p;
  prepare(p, 100, true);  // no satellite in [70, 80): positions 69 and 80 are 11 s apart
  auto motionEdges = [&](double maxGap_s) {
    graph::GssmOptions go;
    go.maxMotionGap_s = maxGap_s;
    graph::GssmGraph g;
    buildInitialGraph(p, go, g);
    return g.motion.size();
  };
  // 90 positions: one chain has 87 white-jerk edges (four positions each); cut at the gap, the
  // chains of 70 and 20 positions have 67 + 17.
  EXPECT_EQ(motionEdges(30.0), 87u);
  EXPECT_EQ(motionEdges(11.0), 87u);
  EXPECT_EQ(motionEdges(10.0), 84u);
}

TEST(GssmBuilder, GapsWithoutDdsWeakenMovingPriorsAndGetNoReverseEdges) {
  // Every SD of positions [40, 75) excluded (as by the post-fit test): those 35 positions have no DD,
  // a 36 s run between positions 39 and 75. The synthetic rover is static, so the forward prediction
  // is too; moved by hand at 2 m/s through the run, it is a moving gap whose priors weaken.
  Prepared p;
  prepare(p, 100, false);
  const auto priorSigmas = [&](const graph::GssmOptions& go, double predictedSpeed_mps) {
    graph::GssmBuilder b(filterOptions(), go, p.s.store);
    graph::GssmState st = b.initialState(p.forward, p.arcs);
    excludeEverySd(p, st, 40, 75);
    b.updateGauge(st);
    for (std::size_t k = 40; k < 75; ++k)
      st.filterPositions_m[k] = st.filterPositions_m[39] + Eigen::Vector3d(predictedSpeed_mps * double(k - 39), 0, 0);
    graph::GssmGraph g;
    b.build(st, g);
    std::map<const graph::Vertex*, double> byVertex;
    for (const auto& e : g.graph.edges())
      if (std::string(e->typeName()) == "PositionPrior") byVertex[e->vertices()[0]] = 1.0 / e->noise().sqrtInformation()(0, 0);
    std::vector<double> sigmas;
    for (const graph::PositionVertex* v : g.positions) sigmas.push_back(byVertex.at(v));
    return sigmas;
  };
  graph::GssmOptions go;
  std::vector<double> sigma = priorSigmas(go, 2.0);
  ASSERT_EQ(sigma.size(), 100u);
  for (std::size_t k = 0; k < 100; ++k)
    EXPECT_NEAR(sigma[k], k >= 40 && k < 75 ? go.movingGapPriorSigma_m : go.positionPriorSigma_m, 1e-9) << k;
  // A stationary prediction keeps its priors; so does a run shorter than movingGapMin_s; 0 = off.
  for (double s : priorSigmas(go, 0.1)) EXPECT_NEAR(s, go.positionPriorSigma_m, 1e-9);
  go.movingGapMin_s = 37.0;
  for (double s : priorSigmas(go, 2.0)) EXPECT_NEAR(s, go.positionPriorSigma_m, 1e-9);
  go.movingGapMin_s = 0.0;
  for (double s : priorSigmas(go, 2.0)) EXPECT_NEAR(s, go.positionPriorSigma_m, 1e-9);

  // The same run gets no-reverse edges on its 36 displacements (39 -> 40 ... 74 -> 75) once the
  // linearisation moves across it (here: everything from position 75 on is 5 m further east).
  const auto noReverseEdges = [&](double shift_m, std::size_t keepCodeOf = 0) {
    graph::GssmOptions o;
    graph::GssmBuilder b(filterOptions(), o, p.s.store);
    graph::GssmState st = b.initialState(p.forward, p.arcs);
    excludeEverySd(p, st, 40, 75);
    for (std::size_t k = 40; k < 75; ++k) {  // code SDs of the epoch's first keepCodeOf satellites back in
      const rtk::EpochRecord& rec = p.s.store.epochs[st.storeEpochs[k]];
      for (std::size_t r = rec.firstSat; r < rec.firstSat + std::min<std::size_t>(keepCodeOf, rec.numSats); ++r)
        for (int f = 0; f < rtk::kMaxFreqSlots; ++f) st.excluded[st.excludedIndex(r, f)] &= uint8_t(~2u);
    }
    b.updateGauge(st);
    const Eigen::Matrix3d enu = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(st.positions_m[40]));
    for (std::size_t k = 75; k < st.positions_m.size(); ++k) st.positions_m[k] += enu.transpose() * Eigen::Vector3d(shift_m, 0, 0);
    graph::GssmGraph g;
    b.build(st, g);
    int count = 0;
    for (const auto& e : g.graph.edges()) count += std::string(e->typeName()) == "NoReverse";
    return count;
  };
  EXPECT_EQ(noReverseEdges(5.0), 36);
  EXPECT_EQ(noReverseEdges(0.0), 0);  // a static rover: no direction of travel
  // Code DDs alone: fewer than noReverseMinCodeDds (3) cannot hold a 3-D position, the run stays
  // one; with 4 code DDs every position of it is measured.
  for (const rtk::SatelliteRecord* r = p.s.store.begin(0); r != p.s.store.end(0); ++r)
    ASSERT_EQ(r->sat.sys, p.s.store.begin(0)->sat.sys);  // one system: n satellites give n - 1 DDs
  EXPECT_EQ(noReverseEdges(5.0, 3), 36);
  EXPECT_EQ(noReverseEdges(5.0, 5), 0);
}

TEST(GssmBuilder, FilterRejectionsConsistentWithTheGraphAreReadmitted) {
  // Positions [20, 30): the filter's gate "rejected" the L1 phase of two satellites and the L1 code
  // of a third (bits 8 / 16); one of the phase SDs really is 0.5 m off (NLOS-like). Against the
  // graph's values (here its start, the converged filter on clean data) the clean ones come back,
  // the bad one stays out, and the graph's own exclusions (bits 1 / 2) are not touched.
  Prepared p;
  prepare(p, 60, false);
  graph::GssmOptions go;
  graph::GssmBuilder b(filterOptions(), go, p.s.store);
  graph::GssmState st = b.initialState(p.forward, p.arcs);
  const auto record = [&](std::size_t pos, std::size_t i) { return std::size_t(p.s.store.epochs[st.storeEpochs[pos]].firstSat) + i; };
  for (std::size_t pos = 20; pos < 30; ++pos) {
    rtk::SatelliteRecord& bad = p.s.store.sats[record(pos, 3)];
    bad.slot[0].roverPhase_cyc += 0.5 / bad.wavelength_m(0);
    st.excluded[st.excludedIndex(record(pos, 2), 0)] |= 8;
    st.excluded[st.excludedIndex(record(pos, 3), 0)] |= 8;
    st.excluded[st.excludedIndex(record(pos, 4), 0)] |= 16;
  }
  st.excluded[st.excludedIndex(record(25, 6), 0)] |= 1;  // the graph's own post-fit exclusion
  b.updateGauge(st);
  graph::GssmGraph g;
  b.build(st, g);
  EXPECT_EQ(b.readmitFilterRejections(st, g, 3.0), 20u);
  for (std::size_t pos = 20; pos < 30; ++pos) {
    EXPECT_EQ(st.excluded[st.excludedIndex(record(pos, 2), 0)], 0) << pos;
    EXPECT_EQ(st.excluded[st.excludedIndex(record(pos, 3), 0)], 8) << pos;
    EXPECT_EQ(st.excluded[st.excludedIndex(record(pos, 4), 0)], 0) << pos;
  }
  EXPECT_EQ(st.excluded[st.excludedIndex(record(25, 6), 0)], 1);
  // Nothing left to test: nothing readmitted.
  EXPECT_EQ(b.readmitFilterRejections(st, g, 3.0), 0u);
}

TEST(GssmBuilder, AnEpochWhoseFilterRejectedMostPhaseKeepsItsSds) {
  // The filter "rejected" the phase of 6 of the 7 satellites on both slots at position 30 (its 12
  // phase DDs: its prediction drifted, the gates threw out good phase) and of 2 satellites on L1
  // at position 40 (2 of 12: NLOS-like). With filterRejectionMaxFraction 0.5 the graph starts
  // without the SDs of 40 only; with 0 (no limit) without both; with Doppler at 30 (the filter's
  // velocity measured: a mass NLOS onset) without both.
  Prepared p;
  prepare(p, 60, false);
  rtk::FilterTrajectory forward = p.forward;
  std::vector<rtk::DdRecord> dds;
  for (rtk::TrajectoryEpoch& te : forward.epochs) {
    const uint32_t first = uint32_t(dds.size());
    dds.insert(dds.end(), p.forward.dds.begin() + te.firstDd, p.forward.dds.begin() + te.firstDd + te.numDd);
    const rtk::SatelliteRecord* s0 = p.s.store.begin(te.storeEpoch);
    const auto reject = [&](int sats, int slots) {
      for (int i = 1; i <= sats; ++i)
        for (int f = 0; f < slots; ++f) {
          rtk::DdRecord d;
          d.sat = s0[i].sat;
          d.ref = s0[0].sat;
          d.slot = uint8_t(f);
          d.phase = true;
          d.rejected = true;
          dds.push_back(d);
        }
    };
    if (te.storeEpoch == 30) reject(6, 2);
    if (te.storeEpoch == 40) reject(2, 1);
    te.firstDd = first;
    te.numDd = uint16_t(dds.size() - first);
  }
  forward.dds = dds;
  const auto excludedAt = [&](double maxFraction, std::size_t e) {
    graph::GssmOptions go;
    go.filterRejectionMaxFraction = maxFraction;
    graph::GssmBuilder b(filterOptions(), go, p.s.store);
    const graph::GssmState st = b.initialState(forward, p.arcs);
    int n = 0;
    for (std::size_t k = p.s.store.epochs[e].firstSat; k < std::size_t(p.s.store.end(e) - p.s.store.sats.data()); ++k)
      for (int f = 0; f < 2; ++f) n += (st.excluded[st.excludedIndex(k, f)] & 8) != 0;
    return n;
  };
  ASSERT_EQ(forward.epochs[30].phaseDds, 12);
  EXPECT_EQ(excludedAt(0.5, 30), 0);
  EXPECT_EQ(excludedAt(0.5, 40), 2);
  EXPECT_EQ(excludedAt(0.0, 30), 12);
  EXPECT_EQ(excludedAt(0.0, 40), 2);
  for (rtk::SatelliteRecord* r = p.s.store.begin(30); r != p.s.store.end(30); ++r) r->slot[0].roverDoppler_Hz = 100.0f;
  EXPECT_EQ(excludedAt(0.5, 30), 12);
}

TEST(GssmBuilder, TheGraphWeighsTheCn0DeficitWithItsOwnWeight) {
  // One satellite's records 10 dB below their epochs' strongest: with gss's cn0DeficitWeight 1 its
  // DD members' sigmas grow by 10^((10 - 4) / 20) (the 4 dB free band), with 0 not at all, whatever
  // the filter's rtk weight (0 in filterOptions()).
  Prepared p;
  prepare(p, 60, false);
  const gnss::SatId weak = p.s.store.sats[p.s.store.epochs[0].firstSat + 2].sat;
  for (rtk::SatelliteRecord& r : p.s.store.sats)
    if (r.sat == weak) r.roverCn0Deficit_dB = 10;
  const auto sigmas = [&](double weight) {
    graph::GssmOptions go;
    go.cn0DeficitWeight = weight;
    graph::GssmGraph g;
    buildInitialGraph(p, go, g);
    std::map<std::pair<uint32_t, int>, double> out;  // (store record, phase 1 / code 0) -> sigma
    for (const graph::GssmGroup& grp : g.groups)
      for (uint32_t k = grp.firstMember; k < grp.firstMember + grp.numMembers; ++k)
        out[{uint32_t(g.members[k].storeSat), grp.phase ? 1 : 0}] = g.members[k].sigma_m;
    return out;
  };
  const auto on = sigmas(1.0), off = sigmas(0.0);
  ASSERT_EQ(on.size(), off.size());
  int weakMembers = 0;
  for (const auto& [key, sigma] : on) {
    const bool isWeak = p.s.store.sats[key.first].sat == weak;
    EXPECT_NEAR(sigma / off.at(key), isWeak ? std::pow(10.0, 0.3) : 1.0, 1e-9);
    weakMembers += isWeak;
  }
  EXPECT_GT(weakMembers, 50);
}

TEST(GssmSolver, FloatSolutionRecoversTruthOnNoiseFreeData) {
  Prepared p;
  prepare(p, 100, false, 0.0, 0.0);
  graph::GssmOptions go;
  go.ambiguityResolution = false;
  go.positionPriorSigma_m = 0;  // the prior would sit on the shifted start
  graph::GssmSolver solver(filterOptions(), go, p.s.store);
  // Start far from the truth: the graph, not the filter, must find it.
  rtk::FilterTrajectory start = p.forward;
  for (rtk::TrajectoryEpoch& te : start.epochs) {
    te.status = rtk::EpochStatus::Float;
    te.floatPos_m[0] += 2.0;
    te.floatPos_m[2] -= 1.5;
  }
  for (rtk::BiasRecord& b : start.biases) b.value_cyc += 3.7;
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(start, p.arcs);
  ASSERT_EQ(sol.size(), 100u);
  for (const rtk::CombinedEpoch& c : sol) {
    EXPECT_LT((c.position_m - p.s.rover).norm(), 1e-4);
    EXPECT_EQ(c.status, rtk::EpochStatus::Float);
    EXPECT_GT(c.covariance_m2.trace(), 0.0);
  }
}

TEST(GssmSolver, ReweightingEndsWhenAPassChangesNothing) {
  // Noise-free: every pooled residual ratio is ~0, so the factors stay at their floor of 1 and the
  // post-fit test finds nothing; the first pass has converged and no re-solve follows it (without
  // the rule: 1 + reweightPasses solves).
  Prepared p;
  prepare(p, 100, false, 0.0, 0.0);
  graph::GssmOptions go;
  go.ambiguityResolution = false;
  graph::GssmSolver solver(filterOptions(), go, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  ASSERT_EQ(sol.size(), 100u);
  EXPECT_EQ(solver.report().solves, 1);
  for (const rtk::CombinedEpoch& c : sol) EXPECT_LT((c.position_m - p.s.rover).norm(), 1e-4);
}

TEST(GssmSolver, ResolvesTrueIntegersInTheGraphAndLabelsEpochsFixed) {
  Prepared p;
  prepare(p, 150, true);
  graph::GssmOptions go;
  // The synthetic noise is white and exactly as modelled: the covariance is taken as given (the
  // default inflation of 9, against canyon errors correlated over an arc, keeps this 140 s session
  // float, which GssmSolver.CovarianceInflationKeepsAMarginalSessionFloat checks).
  go.arCovarianceScale = 1.0;
  graph::GssmSolver solver(filterOptions(), go, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  ASSERT_EQ(sol.size(), 140u);
  const graph::GssmState& st = solver.state();
  const int checked = checkFixedIntegers(p, st);
  std::size_t used = 0;
  for (std::size_t a = 1; a < st.numArcs(); ++a) used += st.role[a] != graph::ArcRole::Unused;
  // Partial AR may leave a few short arcs float; most non-pivot arcs must fix, every one correctly.
  EXPECT_GE(double(checked), 0.75 * double(used - solver.report().components));
  int fixed = 0;
  for (const rtk::CombinedEpoch& c : sol) {
    if (c.status != rtk::EpochStatus::Fixed) continue;
    ++fixed;
    EXPECT_LT((c.position_m - p.s.rover).norm(), 0.01);
    EXPECT_GE(c.ratio, go.ratioThreshold);
    EXPECT_LT(std::sqrt(c.covariance_m2.trace()), go.maxFixedPositionSigma_m);
  }
  EXPECT_EQ(fixed, 140);
  EXPECT_EQ(solver.report().fixedEpochs, 140u);
}

TEST(GssmSolver, CovarianceInflationKeepsAMarginalSessionFloat) {
  // The same session with the code as weak as with Doppler (this synthetic session has none): with
  // the covariance inflated 9x nothing is fixed, and so nothing wrongly; with the default 4x (white
  // synthetic noise: the inflation is not needed here) it resolves, to the true integers.
  Prepared p;
  prepare(p, 150, true);
  graph::GssmOptions go;
  go.codePhaseRatioWithoutDoppler = go.codePhaseRatio;
  // The two blocks around the 10 s hole not tied by the motion model (bridged, one arc fixes,
  // correctly: the session is then less marginal).
  go.maxMotionGap_s = 5.0;
  ASSERT_LT(go.arCovarianceScale, 9.0);
  graph::GssmOptions inflated = go;
  inflated.arCovarianceScale = 9.0;
  graph::GssmSolver floatSolver(filterOptions(), inflated, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = floatSolver.solve(p.forward, p.arcs);
  ASSERT_EQ(sol.size(), 140u);
  EXPECT_EQ(floatSolver.report().fixedEpochs, 0u);
  EXPECT_EQ(floatSolver.report().arcsFixed, 0u);
  graph::GssmSolver solver(filterOptions(), go, p.s.store);
  for (const rtk::CombinedEpoch& c : solver.solve(p.forward, p.arcs))
    if (c.status == rtk::EpochStatus::Fixed) {
      EXPECT_LT((c.position_m - p.s.rover).norm(), 0.01);
    }
  checkFixedIntegers(p, solver.state());
}

TEST(GssmSolver, TheFiltersWholeFixedSetIsAdoptedOnlyWhenTheGraphsJointCovarianceAgrees) {
  // The marginal session above with the covariance inflated 9x: the graph alone fixes nothing and
  // the filter's fixed pairs fail the pairwise test (off here: max offset 0). Tested as whole sets
  // (filterFixSetMinSatellites, chi-square on the joint covariance), the filter's true integers
  // are adopted and the epochs they fix are labelled fixed, every one at the truth; the same sets
  // with one integer off by a cycle are refused and nothing is fixed.
  const auto run = [](int offsetCycles, int& fixedEpochs) {
    Prepared p;
    prepare(p, 150, true);
    graph::GssmOptions go;
    go.codePhaseRatioWithoutDoppler = go.codePhaseRatio;
    go.maxMotionGap_s = 5.0;
    go.arCovarianceScale = 9.0;
    go.filterFixMaxOffset_cyc = 0.0;
    go.filterFixSetMinSatellites = 5;
    std::size_t fixesWithTheFilter = 0;
    for (rtk::TrajectoryEpoch& te : p.forward.epochs) {
      fixesWithTheFilter += te.numFix > 0;
      if (te.numFix > 0) p.forward.fixes[te.firstFix].value_cyc += offsetCycles;  // one pair per set
    }
    EXPECT_GT(fixesWithTheFilter, 0u);  // (the filter hands on each fixed pair once: at its first epoch)
    graph::GssmSolver solver(filterOptions(), go, p.s.store);
    const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
    EXPECT_EQ(sol.size(), 140u);
    fixedEpochs = 0;
    for (const rtk::CombinedEpoch& c : sol)
      if (c.status == rtk::EpochStatus::Fixed) {
        ++fixedEpochs;
        EXPECT_LT((c.position_m - p.s.rover).norm(), 0.01);
      }
    // Every arc tied to its anchor by adopted integers holds the true DD integer.
    const graph::GssmState& st = solver.state();
    for (std::size_t a = 1; a < st.numArcs(); ++a) {
      int64_t oa = 0, oAnchor = 0;
      if (st.role[a] == graph::ArcRole::Unused || st.anchor[a] == a ||
          st.clusterRoot(uint32_t(a), oa) != st.clusterRoot(st.anchor[a], oAnchor))
        continue;
      const rtk::ArcInfo &arc = p.arcs[a - 1], &anchor = p.arcs[st.anchor[a] - 1];
      EXPECT_EQ(oa - oAnchor, -p.s.ddInteger(anchor.sat.prn, arc.sat.prn, arc.slot)) << arc.sat.toString();
    }
    return solver.report().fixedEpochs;
  };
  int withTruth = 0, withOffset = 0;
  run(0, withTruth);
  run(1, withOffset);
  EXPECT_GT(withTruth, 100);
  EXPECT_EQ(withOffset, 0);
}

TEST(GssmSolver, EnoughSatellitesGiveTheCodeItsRedundantWeight) {
  // The marginal session above (code as weak as with Doppler, covariance inflated 9x: nothing
  // fixed) has 7 satellites: with code_redundant_min_sats 7 its code takes code_ratio_redundant and
  // the session resolves to the true integers; with 8 (more than it has) it stays float.
  for (const int minSats : {7, 8}) {
    Prepared p;
    prepare(p, 150, true);
    graph::GssmOptions go;
    go.codePhaseRatioWithoutDoppler = go.codePhaseRatio;
    go.arCovarianceScale = 9.0;
    go.codeRedundantMinSatellites = minSats;
    ASSERT_LT(go.codePhaseRatioRedundant, go.codePhaseRatio);
    graph::GssmSolver solver(filterOptions(), go, p.s.store);
    const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
    ASSERT_EQ(sol.size(), 140u);
    if (minSats == 8) {
      EXPECT_EQ(solver.report().fixedEpochs, 0u);
      continue;
    }
    EXPECT_GT(solver.report().fixedEpochs, 100u);
    EXPECT_GT(checkFixedIntegers(p, solver.state()), 0);
    for (const rtk::CombinedEpoch& c : sol)
      if (c.status == rtk::EpochStatus::Fixed) {
        EXPECT_LT((c.position_m - p.s.rover).norm(), 0.01);
      }
  }
}

TEST(GssmSolver, WithoutDopplerTheCodeCarriesTheSessionToCorrectFixes) {
  // No Doppler: the code keeps its weight (code_ratio_without_doppler) and the same marginal
  // session resolves, every fixed epoch within 1 cm of the truth.
  Prepared p;
  prepare(p, 150, true);
  const graph::GssmOptions go;
  ASSERT_LT(go.codePhaseRatioWithoutDoppler, go.codePhaseRatio);
  graph::GssmSolver solver(filterOptions(), go, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  ASSERT_EQ(sol.size(), 140u);
  int fixed = 0;
  for (const rtk::CombinedEpoch& c : sol)
    if (c.status == rtk::EpochStatus::Fixed) {
      ++fixed;
      EXPECT_LT((c.position_m - p.s.rover).norm(), 0.01);
    }
  EXPECT_GT(fixed, 100);
}

TEST(GssmSolver, ShortAmbiguityWindowsFixAnOpenStretchNextToBiasedArcs) {
  // Epochs 0-11: the 7 satellites in the open. From 12 on the three lowest come over reflected
  // paths (new arcs, LLI): their code and phase are metres long, so their floats sit a fraction of
  // a cycle off any integer. A 30-position LAMBDA set joins the open stretch's arcs to theirs; a
  // 10 s window holds the open stretch alone and must fix it (to the true integers).
  constexpr int kOpen = 12;
  const double extraPath_m[3] = {2.71, 4.13, 3.37};
  auto session = [&](double smallWindow_s, int& fixedOpen, int& fixedTotal) {
    Prepared p;
    p.s.codeNoise_m = 0.3;
    p.s.phaseNoise_m = 0.002;
    p.s.build(40, [](int, int) { return true; });
    for (std::size_t e = kOpen; e < p.s.store.size(); ++e)
      for (uint32_t i = 0; i < p.s.store.epochs[e].numSats; ++i) {
        rtk::SatelliteRecord& r = p.s.store.sats[p.s.store.epochs[e].firstSat + i];
        const int low = r.sat.prn == 24 ? 0 : r.sat.prn == 28 ? 1 : r.sat.prn == 19 ? 2 : -1;
        if (low < 0) continue;
        for (int k = 0; k < 2; ++k) {
          r.slot[k].roverPhase_cyc += extraPath_m[low] / r.wavelength_m(k);
          r.slot[k].roverCode_m += extraPath_m[low];
          r.slot[k].lli = e == kOpen;
        }
      }
    p.arcs = rtk::SlipDetector(filterOptions()).run(p.s.store);
    p.forward = rtk::runPass(filterOptions(), p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
    graph::GssmOptions go;
    go.arCovarianceScale = 1.0;  // white synthetic noise
    go.arSmallWindow_s = smallWindow_s;
    graph::GssmSolver solver(filterOptions(), go, p.s.store);
    const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
    checkFixedIntegers(p, solver.state());
    fixedOpen = fixedTotal = 0;
    for (std::size_t e = 0; e < sol.size(); ++e) {
      if (sol[e].status != rtk::EpochStatus::Fixed) continue;
      EXPECT_LT((sol[e].position_m - p.s.rover).norm(), 0.05) << "epoch " << e;
      fixedOpen += e < std::size_t(kOpen);
      ++fixedTotal;
    }
  };
  int openWithout = 0, totalWithout = 0, openWith = 0, totalWith = 0;
  session(0.0, openWithout, totalWithout);
  session(10.0, openWith, totalWith);
  EXPECT_EQ(openWith, kOpen);
  EXPECT_EQ(openWithout, 0);  // (and none later: the reflected arcs never validate)
  EXPECT_EQ(totalWithout, 0);
  EXPECT_EQ(totalWith, kOpen);
}

TEST(GssmSolver, NoFixWhenAmbiguitiesAreNotDetermined) {
  // Code noise of 30 m and a 6-epoch session: the float ambiguities are metres wide; the graph must
  // not call anything fixed (a wrong fix would be worse than a float).
  Prepared p;
  rtk::RtkOptions o = filterOptions();
  o.arMode = rtk::ArMode::Off;
  prepare(p, 6, false, 30.0, 0.002, o);
  const graph::GssmOptions go;
  graph::GssmSolver solver(o, go, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  ASSERT_EQ(sol.size(), 6u);
  for (const rtk::CombinedEpoch& c : sol) EXPECT_EQ(c.status, rtk::EpochStatus::Float);
}

TEST(GssmSolver, PostfitTestRemovesOutliers) {
  Prepared p;
  p.s.codeNoise_m = 0.3;
  p.s.phaseNoise_m = 0.002;
  p.s.build(60, [](int, int) { return true; });
  // A 29 m code outlier on G19 L1 at epoch 30 (inside the filter's 30 m gate: the graph's own test
  // must find it) and a 0.3 m phase error on G07 L2 at epoch 20.
  for (std::size_t e : {std::size_t(20), std::size_t(30)})
    for (rtk::SatelliteRecord* s = p.s.store.begin(e); s != p.s.store.end(e); ++s) {
      if (e == 30 && s->sat.prn == 19) s->slot[0].roverCode_m += 29.0;
      if (e == 20 && s->sat.prn == 7) s->slot[1].roverPhase_cyc += 0.3 / s->wavelength_m(1);
    }
  rtk::RtkOptions o = filterOptions();
  o.slipGeometryFree_m = 0;  // keep the phase error inside its arc
  o.slipMelbourneWubbena_cyc = 0;
  o.phaseGateSigmas = 0;  // and inside the filter's gates (its sigma gate would reject it first)
  rtk::SlipDetector d(o);
  p.arcs = d.run(p.s.store);
  p.forward = rtk::runPass(o, p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
  graph::GssmOptions go;
  go.codePhaseRatio = 100;  // code sigma 0.6-2 m: the outlier is > 10 sigma
  graph::GssmSolver solver(o, go, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  EXPECT_GE(solver.report().excludedCode, 1u);
  EXPECT_GE(solver.report().excludedPhase, 1u);
  EXPECT_EQ(solver.state().excluded[solver.state().excludedIndex(p.s.store.epochs[30].firstSat + 4, 0)] & 2, 2);
  for (const rtk::CombinedEpoch& c : sol) EXPECT_LT((c.position_m - p.s.rover).norm(), 0.01);
  EXPECT_GT(checkFixedIntegers(p, solver.state()), 0);
}

namespace {
/** The standard session with PRN 3 (the highest) as a QZSS satellite, the only one of its system:
 *  in every epoch a lone satellite, which no DD group of its own can hold. In [30, 70) only it and
 *  G07, G11, G14 are up: two GPS DDs per slot, three with the QZSS one. */
rtk::RtkOptions loneQzssSession(Prepared& p, double codeNoise_m, double phaseNoise_m) {
  p.s.codeNoise_m = codeNoise_m;
  p.s.phaseNoise_m = phaseNoise_m;
  p.s.build(100, [](int e, int i) { return !(e >= 30 && e < 70 && i > 3); });
  for (rtk::SatelliteRecord& r : p.s.store.sats)
    if (r.sat.prn == 3) r.sat = gnss::SatId(gnss::GnssSystem::QZSS, 3);
  rtk::RtkOptions o = filterOptions();
  o.systems = gnss::systemBit(gnss::GnssSystem::GPS) | gnss::systemBit(gnss::GnssSystem::QZSS);
  rtk::SlipDetector d(o);
  p.arcs = d.run(p.s.store);
  p.forward = rtk::runPass(o, p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr, rtk::TrajectoryDetail::Graph);
  return o;
}

uint32_t qzssArc(const Prepared& p, int slot) {
  for (std::size_t a = 0; a < p.arcs.size(); ++a)
    if (p.arcs[a].sat.sys == gnss::GnssSystem::QZSS && p.arcs[a].slot == slot) return uint32_t(a + 1);
  return 0;
}
}  // namespace

TEST(GssmBuilder, ALoneQzssSatelliteJoinsTheGraphThroughInterSystemDifferences) {
  Prepared p;
  const rtk::RtkOptions o = loneQzssSession(p, 0.0, 0.0);
  ASSERT_EQ(gss::rtk::slotWavelength_m(gnss::GnssSystem::QZSS, 1, 0), gss::rtk::slotWavelength_m(gnss::GnssSystem::GPS, 1, 0));
  for (const graph::InterSystemPairs pairs : {graph::InterSystemPairs::Off, graph::InterSystemPairs::GpsQzss}) {
    graph::GssmOptions go;
    go.interSystemPhase = go.interSystemCode = pairs;
    graph::GssmBuilder b(o, go, p.s.store);
    graph::GssmState st = b.initialState(p.forward, p.arcs);
    b.updateGauge(st);
    graph::GssmGraph g;
    b.build(st, g);
    const uint32_t j1 = qzssArc(p, 0);
    ASSERT_GT(j1, 0u);
    if (pairs == graph::InterSystemPairs::Off) {
      EXPECT_EQ(st.role[j1], graph::ArcRole::Unused);  // in no group: no vertex, nothing measured
      EXPECT_TRUE(g.crossEdges.empty());
      continue;
    }
    // Its own gauge component (held: the edge's bias absorbs its offset); one phase and one code
    // edge per epoch and slot; one phase bias per slot (one component pair) and one code bias per slot.
    EXPECT_EQ(st.role[j1], graph::ArcRole::Pivot);
    ASSERT_NE(g.ambiguities[j1], nullptr);
    EXPECT_EQ(g.crossEdges.size(), 100u * 2 * 2);
    EXPECT_EQ(g.interSystemBiases.size(), 4u);
    // Noise-free: at the truth (position, true SD integers n_r - n_b, biases 0: no receiver
    // inter-system bias, each SD its true value) every inter-system residual vanishes.
    for (graph::PositionVertex* x : g.positions) x->setValue(p.s.rover);
    for (std::size_t a = 1; a < g.ambiguities.size(); ++a) {
      if (!g.ambiguities[a]) continue;
      const rtk::ArcInfo& arc = p.arcs[a - 1];
      for (const auto& sat : p.s.sats)
        if (sat.prn == arc.sat.prn)
          g.ambiguities[a]->setValue(graph::AmbiguityVertex::Value::Constant(
              double(arc.slot == 0 ? sat.n1r - sat.n1b : sat.n2r - sat.n2b)));
    }
    for (auto& [key, bias] : g.interSystemBiases) bias->setValue(graph::InterSystemBiasVertex::Value::Zero());
    for (const graph::GssmCrossEdge& ce : g.crossEdges) {
      const graph::Edge& e = *g.graph.edges()[ce.edgeIndex];
      EXPECT_EQ(e.residualDimension(), 1);
      EXPECT_EQ(ce.numMembers, ce.position >= 30 && ce.position < 70 ? 4 : 7);
      Eigen::VectorXd r(1);
      e.evaluateError(r, nullptr);
      EXPECT_LT(std::fabs(r(0)), 1e-6) << ce.position << " slot " << int(ce.slot) << " phase " << ce.phase;
    }
  }
}

TEST(GssmBuilder, WithoutAnyDdTheInterSystemRuleForSuchEpochsJoinsTheSystems) {
  // [30, 70): G11 and G14 excluded (as the post-fit test might), G07 and the QZSS satellite left,
  // one per system: no DD at all. With the every-epoch rule off, GssmOptions::interSystemWithoutDds
  // still joins them there, and only there.
  Prepared p;
  const rtk::RtkOptions o = loneQzssSession(p, 0.0, 0.0);
  for (const graph::InterSystemPairs withoutDds : {graph::InterSystemPairs::Off, graph::InterSystemPairs::GpsQzss}) {
    graph::GssmOptions go;
    go.interSystemPhase = go.interSystemCode = graph::InterSystemPairs::Off;
    go.interSystemWithoutDds = withoutDds;
    graph::GssmBuilder b(o, go, p.s.store);
    graph::GssmState st = b.initialState(p.forward, p.arcs);
    ASSERT_EQ(st.storeEpochs.size(), 100u);
    for (std::size_t k = 30; k < 70; ++k)
      for (const rtk::SatelliteRecord* r = p.s.store.begin(k); r != p.s.store.end(k); ++r)
        if (r->sat.prn == 11 || r->sat.prn == 14)
          for (int f = 0; f < 2; ++f)
            st.excluded[st.excludedIndex(std::size_t(r - p.s.store.sats.data()), f)] |= graph::kExcludedPhase | graph::kExcludedCode;
    b.updateGauge(st);
    graph::GssmGraph g;
    b.build(st, g);
    if (withoutDds == graph::InterSystemPairs::Off) {
      EXPECT_TRUE(g.crossEdges.empty());
      continue;
    }
    EXPECT_EQ(g.crossEdges.size(), 40u * 2 * 2);
    for (const graph::GssmCrossEdge& ce : g.crossEdges) {
      EXPECT_GE(ce.position, 30u);
      EXPECT_LT(ce.position, 70u);
      EXPECT_EQ(ce.numMembers, 2);
    }
  }
}

TEST(GssmSolver, ALoneQzssSatelliteNarrowsTheFloatSolution) {
  // Noise-free, the float solution with inter-system edges recovers the truth (model and bias
  // start consistent); with noise, the lone satellite adds a direction where GPS has two DDs.
  {
    Prepared p;
    const rtk::RtkOptions o = loneQzssSession(p, 0.0, 0.0);
    graph::GssmOptions go;
    go.ambiguityResolution = false;
    graph::GssmSolver solver(o, go, p.s.store);
    const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
    ASSERT_EQ(sol.size(), 100u);
    for (const rtk::CombinedEpoch& c : sol) EXPECT_LT((c.position_m - p.s.rover).norm(), 1e-4);
  }
  Prepared p;
  const rtk::RtkOptions o = loneQzssSession(p, 0.3, 0.003);
  double sigma2[2] = {0, 0}, growth[2] = {0, 0}, err2[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    graph::GssmOptions go;
    go.ambiguityResolution = false;
    go.interSystemPhase = go.interSystemCode = k == 0 ? graph::InterSystemPairs::Off : graph::InterSystemPairs::GpsQzss;
    graph::GssmSolver solver(o, go, p.s.store);
    const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
    ASSERT_EQ(sol.size(), 100u);
    for (std::size_t e = 30; e < 70; ++e) {
      sigma2[k] += sol[e].covariance_m2.trace();
      err2[k] += (sol[e].position_m - p.s.rover).squaredNorm();
      growth[k] = std::max(growth[k], sol[e].covariance_m2.trace() / sol[25].covariance_m2.trace());
    }
  }
  // Measured: without it the stretch's variance grows to 1.17x the open epochs', with it it stays
  // flat (1.000), and its sum is 0.55x; the errors (float ambiguities, common to all epochs) stay
  // within 3 sigma.
  EXPECT_GT(growth[0], 1.1);
  EXPECT_LT(growth[1], 1.02);
  EXPECT_LT(sigma2[1], 0.65 * sigma2[0]) << sigma2[0] << " " << sigma2[1];
  EXPECT_LT(err2[1], 9.0 * sigma2[1]);
}

TEST(GssmSolver, TheStatusSinkGetsEveryPositionsSdResidualsLessTheCommonMode) {
  // Noise-free but for 2 cm more phase on G07 L1 at epoch 50: its status residual (measured -
  // modelled, less the group's weighted mean) is positive, the others of its group share the
  // opposite, and every group's residuals sum to 0 with weights 1/sigma^2.
  Prepared p;
  p.s.build(100, [](int, int) { return true; });
  const rtk::RtkOptions o = graph::test_support::addPhaseErrorAndRunForward(p, 50);
  graph::GssmOptions go;
  go.ambiguityResolution = false;
  go.postfitSigmaFactor = 0;  // keep it in its group
  graph::GssmSolver solver(o, go, p.s.store);
  std::vector<graph::GssmEpochStatus> seen;
  solver.setStatusSink([&](const graph::GssmEpochStatus& e) { seen.push_back(e); });
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  ASSERT_EQ(seen.size(), sol.size());
  for (std::size_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].storeEpoch, k);
    EXPECT_EQ(seen[k].epoch.time, sol[k].time);
    ASSERT_EQ(seen[k].sds.size(), std::size_t(p.s.store.epochs[k].numSats) * 2);
    double sum[2] = {0, 0};
    for (const graph::GssmSdStatus& sd : seen[k].sds) {
      EXPECT_EQ(sd.phaseUsed, 1);
      EXPECT_EQ(sd.codeUsed, 1);
      EXPECT_TRUE(sd.hasRef);
      EXPECT_GT(sd.arc, 0u);
      sum[sd.slot] += sd.phaseResidual_m / (sd.phaseSigma_m * sd.phaseSigma_m);
      const bool injected = k == 50 && sd.slot == 0 && p.s.store.sats[sd.storeSat].sat.prn == 7;
      if (injected) {
        EXPECT_GT(sd.phaseResidual_m, 0.005);
      } else if (k == 50 && sd.slot == 0) {
        EXPECT_LT(sd.phaseResidual_m, 0.0);
      } else if (k < 45 || k > 55) {
        EXPECT_LT(std::fabs(sd.phaseResidual_m), 1e-3) << k;
      }
    }
    for (double x : sum) EXPECT_LT(std::fabs(x), 1e-3 / (0.003 * 0.003)) << k;
  }
}

TEST(GssmBuilder, RefreshInPlaceEqualsARebuild) {
  // What a reweighting pass changes (variance factors, an excluded SD, moved positions) applied to a
  // built graph in place must give exactly the edges a rebuild of the new state gives.
  Prepared p;
  prepare(p, 60, false);
  const graph::GssmOptions go;
  graph::GssmBuilder b(filterOptions(), go, p.s.store);
  graph::GssmState st = b.initialState(p.forward, p.arcs);
  b.updateGauge(st);
  graph::GssmGraph g;
  b.build(st, g);
  const std::size_t edges = g.graph.edges().size();
  ASSERT_GT(g.motion.size(), 0u);
  for (std::size_t k = 10; k < 20; ++k) st.phaseFactor[k] = 2.5f;
  st.codeFactor[30] = 4.0f;
  for (std::size_t k = 0; k < st.positions_m.size(); ++k) st.positions_m[k] += Eigen::Vector3d(0.3, -0.2, 0.1);
  // Exclude the phase of a non-reference member of a group with >= 3 members at position 25.
  const graph::GssmGroup* group = nullptr;
  for (const graph::GssmGroup& grp : g.groups)
    if (grp.position == 25 && grp.type == graph::GssmGroup::Phase && grp.numMembers >= 3) group = &grp;
  ASSERT_NE(group, nullptr);
  const graph::GssmMember& dropped = g.members[group->firstMember + 1];
  st.excluded[st.excludedIndex(dropped.storeSat, dropped.slot)] |= 1;
  const std::vector<graph::ArcRole> roles = st.role;
  b.updateGauge(st);
  ASSERT_EQ(st.role, roles);
  // The graph's vertices hold the values of the state (as after a solve).
  for (std::size_t k = 0; k < st.positions_m.size(); ++k) g.positions[k]->setValue(st.positions_m[k]);
  std::size_t replaced = 0;
  ASSERT_TRUE(b.refresh(st, g, [&](std::size_t index, std::unique_ptr<graph::Edge> e) {
    g.graph.replaceEdge(index, std::move(e));
    ++replaced;
    return true;
  }));
  EXPECT_GE(replaced, 10u * 2u + 1u);  // the reweighted phase groups (both slots), the reduced group, ...
  EXPECT_LT(replaced, edges);          // ... but not the untouched groups and priors
  graph::GssmGraph fresh;
  b.build(st, fresh);
  ASSERT_EQ(fresh.graph.edges().size(), edges);
  ASSERT_EQ(fresh.groups.size(), g.groups.size());
  for (std::size_t k = 0; k < edges; ++k) {
    const graph::Edge& a = *g.graph.edges()[k];
    const graph::Edge& c = *fresh.graph.edges()[k];
    ASSERT_EQ(a.residualDimension(), c.residualDimension()) << k << " " << a.typeName();
    EXPECT_STREQ(a.typeName(), c.typeName());
    EXPECT_EQ(a.squaredWhitenedNorm(), c.squaredWhitenedNorm()) << k << " " << a.typeName();
  }
  for (std::size_t i = 0; i < g.groups.size(); ++i) {
    ASSERT_EQ(g.groups[i].numMembers, fresh.groups[i].numMembers);
    for (std::size_t m = 0; m < g.groups[i].numMembers; ++m) {
      EXPECT_EQ(g.members[g.groups[i].firstMember + m].storeSat, fresh.members[fresh.groups[i].firstMember + m].storeSat);
      EXPECT_EQ(g.members[g.groups[i].firstMember + m].sigma_m, fresh.members[fresh.groups[i].firstMember + m].sigma_m);
    }
  }
  // A state the graph cannot follow in place (a group left with one member) is refused.
  for (std::size_t m = 1; m < group->numMembers; ++m) {
    const graph::GssmMember& gm = g.members[group->firstMember + m];
    st.excluded[st.excludedIndex(gm.storeSat, gm.slot)] |= 1;
  }
  EXPECT_FALSE(b.refresh(st, g, [&](std::size_t index, std::unique_ptr<graph::Edge> e) {
    g.graph.replaceEdge(index, std::move(e));
    return true;
  }));
}

namespace {

rtk::RtkOptions glonassOptions(bool glonassAr) {
  rtk::RtkOptions o = filterOptions();
  o.systems |= gnss::systemBit(gnss::GnssSystem::GLONASS);
  o.glonassAr = glonassAr;
  return o;
}

bool isGlonassArc(const Prepared& p, std::size_t arc) { return p.arcs[arc - 1].sat.sys == gnss::GnssSystem::GLONASS; }

}  // namespace

TEST(GssmGlonass, PhaseGroupsCarryEachSatellitesWavelength) {
  // The GLONASS satellites get their own phase and code groups per slot, their own gauge components,
  // and phase edges with one wavelength per satellite.
  Prepared p;
  const rtk::RtkOptions o = glonassOptions(false);
  prepare(p, 100, true, 0.3, 0.002, o, true);
  const graph::GssmOptions go;
  graph::GssmBuilder b(o, go, p.s.store);
  graph::GssmState st = b.initialState(p.forward, p.arcs);
  EXPECT_EQ(b.updateGauge(st), 8u);  // (GPS, GLONASS) x two slots x two time blocks
  std::size_t glonassArcs = 0;
  for (std::size_t a = 1; a < st.numArcs(); ++a)
    glonassArcs += isGlonassArc(p, a) && st.role[a] != graph::ArcRole::Unused;
  EXPECT_EQ(glonassArcs, (4u * 2u + 1u) * 2u);  // 4 satellites x 2 time blocks, R02's gap, x 2 slots
  graph::GssmGraph g;
  b.build(st, g);
  std::size_t phaseGroups = 0, codeGroups = 0;
  for (const graph::GssmGroup& grp : g.groups) {
    if (grp.system != uint8_t(gnss::GnssSystem::GLONASS)) continue;
    ++(grp.type == graph::GssmGroup::Phase ? phaseGroups : codeGroups);
    ASSERT_EQ(grp.numMembers, st.storeEpochs[grp.position] >= 20 && st.storeEpochs[grp.position] < 30 ? 3u : 4u);
    if (grp.type != graph::GssmGroup::Phase) continue;
    const auto* e = dynamic_cast<const graph::DoubleDifferenceGroupEdge*>(grp.edge);
    ASSERT_NE(e, nullptr);
    for (int k = 0; k + 1 < grp.numMembers; ++k)
      EXPECT_EQ(e->otherWavelength_m(k),
                p.s.store.sats[g.members[grp.firstMember + 1 + std::size_t(k)].storeSat].wavelength_m(grp.slot));
    EXPECT_NE(e->otherWavelength_m(0), e->otherWavelength_m(1));
  }
  EXPECT_EQ(phaseGroups, 90u * 2u);
  EXPECT_EQ(codeGroups, 90u * 2u);
}

TEST(GssmGlonass, FloatSolutionRecoversTruthOnNoiseFreeData) {
  // Noise-free G+R: the float graph must land on the truth. With one wavelength per group a float
  // arc would absorb (lambda_ref - lambda_k) N_k under one reference, but not across R02's gap,
  // where the GLONASS reference changes.
  Prepared p;
  const rtk::RtkOptions o = glonassOptions(false);
  prepare(p, 100, false, 0.0, 0.0, o, true);
  graph::GssmOptions go;
  go.ambiguityResolution = false;
  go.positionPriorSigma_m = 0;
  graph::GssmSolver solver(o, go, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  ASSERT_EQ(sol.size(), 100u);
  for (const rtk::CombinedEpoch& c : sol) EXPECT_LT((c.position_m - p.s.rover).norm(), 1e-4);
  EXPECT_LT(solver.report().finalCost, 1e-6);
}

TEST(GssmGlonass, ArcsStayFloatAndOutOfQ1WithoutGlonassAr) {
  // rtk.glonass_ar off: the GLONASS arcs are in the graph but never fixed, and their DDs do not
  // count for Q=1 (12 fixed GPS DDs of 18 phase DDs would fail min_fixed_dd_fraction 0.7).
  Prepared p;
  const rtk::RtkOptions o = glonassOptions(false);
  prepare(p, 150, true, 0.3, 0.002, o, true);
  graph::GssmOptions go;
  go.arCovarianceScale = 1.0;  // white synthetic noise (see ResolvesTrueIntegersInTheGraphAndLabelsEpochsFixed)
  ASSERT_GT(go.minFixedDdFraction, 12.0 / 18.0);
  graph::GssmSolver solver(o, go, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  ASSERT_EQ(sol.size(), 140u);
  const graph::GssmState& st = solver.state();
  std::size_t glonassInGraph = 0, gpsFixed = 0;
  for (std::size_t a = 1; a < st.numArcs() && a <= p.arcs.size(); ++a) {
    if (st.role[a] == graph::ArcRole::Unused) continue;
    if (isGlonassArc(p, a)) {
      ++glonassInGraph;
      EXPECT_NE(st.role[a], graph::ArcRole::Fixed) << p.arcs[a - 1].sat.toString();
    } else {
      gpsFixed += st.role[a] == graph::ArcRole::Fixed;
    }
  }
  EXPECT_EQ(glonassInGraph, 18u);
  EXPECT_GT(gpsFixed, 0u);
  checkFixedIntegers(p, st);
  EXPECT_EQ(solver.report().fixedEpochs, 140u);
  for (const rtk::CombinedEpoch& c : sol) EXPECT_LT((c.position_m - p.s.rover).norm(), 0.01);
}

TEST(GssmGlonass, ArcsFixToTheTrueIntegersWithGlonassAr) {
  // rtk.glonass_ar on: the GLONASS arcs resolve too, relative to their own pivot (a common integer
  // shift of a GLONASS component is its gauge, not an integer to resolve), to the true DD integers.
  Prepared p;
  const rtk::RtkOptions o = glonassOptions(true);
  prepare(p, 150, true, 0.3, 0.002, o, true);
  graph::GssmOptions go;
  go.arCovarianceScale = 1.0;
  graph::GssmSolver solver(o, go, p.s.store);
  const std::vector<rtk::CombinedEpoch> sol = solver.solve(p.forward, p.arcs);
  ASSERT_EQ(sol.size(), 140u);
  const graph::GssmState& st = solver.state();
  std::size_t glonassFixed = 0;
  for (std::size_t a = 1; a < st.numArcs() && a <= p.arcs.size(); ++a)
    if (isGlonassArc(p, a)) {
      glonassFixed += st.role[a] == graph::ArcRole::Fixed;
      if (st.role[a] != graph::ArcRole::Unused && st.anchor[a] <= p.arcs.size()) {
        EXPECT_TRUE(isGlonassArc(p, st.anchor[a]));
      }
    }
  EXPECT_GE(glonassFixed, 10u);  // 18 arcs less 4 pivots, partial AR may leave a short one
  EXPECT_GT(checkFixedIntegers(p, st), 20);
  EXPECT_EQ(solver.report().fixedEpochs, 140u);
  for (const rtk::CombinedEpoch& c : sol) EXPECT_LT((c.position_m - p.s.rover).norm(), 0.01);
}

TEST(GssmSolver, CorrelatedPhaseNoiseAt10HzWidensTheOutputSigmas) {
  // 10 Hz static session (30 s), rover phase noise 5 mm either white or AR(1) with lag-1
  // correlation 0.95 (a Gauss-Markov time of 2 s): the graph weights every epoch as independent,
  // so with correlation_time = 1 s the correlated session's position covariances grow by the
  // residuals' long-run factor (1 + 2 sum_{k<10} 0.95^k ~ 13 for the raw noise; the post-fit
  // residuals keep part of it), the white one's hardly; positions are the same either way.
  auto run = [](double rho, double correlationTime_s, std::vector<rtk::CombinedEpoch>& sol) {
    Prepared p;
    p.s.interval_s = 0.1;
    p.s.phaseNoiseCorrelation = rho;
    prepare(p, 300, false, 0.3, 0.005);
    graph::GssmOptions go;
    go.correlationTime_s = correlationTime_s;
    graph::GssmSolver solver(filterOptions(), go, p.s.store);
    sol = solver.solve(p.forward, p.arcs);
  };
  for (const double rho : {0.95, 0.0}) {
    std::vector<rtk::CombinedEpoch> on, off;
    run(rho, 1.0, on);
    run(rho, 0.0, off);
    const double ratio = meanCovarianceRatio(on, off);
    // Measured: 2.5 correlated, 1.000 white (1.000 for both without the scaling).
    if (rho > 0) {
      EXPECT_GT(ratio, 2.0);
    } else {
      EXPECT_LT(ratio, 1.3);
    }
  }
}

TEST(FixedDdResiduals, ChiSquareEqualsTheDenseFormOverTheFixedMembers) {
  Prepared p;
  prepare(p, 20, false);
  graph::GssmGraph g;
  buildInitialGraph(p, graph::GssmOptions{}, g);
  int groups = 0;
  Eigen::VectorXd scratch;
  for (const graph::GssmGroup& grp : g.groups) {
    if (grp.type != graph::GssmGroup::Phase || grp.numMembers < 4) continue;
    const int m = int(grp.numMembers) - 1;
    Eigen::VectorXd r(m);
    grp.edge->evaluateError(r, nullptr);
    ASSERT_GT(r.norm(), 0.0);  // the filter's values, not the truth: non-zero residuals
    Eigen::VectorXd sd(grp.numMembers);
    for (std::size_t i = 0; i < grp.numMembers; ++i) sd(Eigen::Index(i)) = g.members[grp.firstMember + i].sigma_m;
    const Eigen::MatrixXd C = graph::doubleDifferenceCovariance(sd);
    for (bool everyOther : {false, true}) {
      auto fixedDd = [&](std::size_t k) { return !everyOther || k % 2 == 1; };
      std::vector<int> keep;
      for (int k = 1; k <= m; ++k)
        if (fixedDd(std::size_t(k))) keep.push_back(k - 1);
      Eigen::VectorXd rk(Eigen::Index(keep.size()));
      Eigen::MatrixXd Ck(Eigen::Index(keep.size()), Eigen::Index(keep.size()));
      for (std::size_t i = 0; i < keep.size(); ++i) {
        rk(Eigen::Index(i)) = r(keep[i]);
        for (std::size_t j = 0; j < keep.size(); ++j) Ck(Eigen::Index(i), Eigen::Index(j)) = C(keep[i], keep[j]);
      }
      const double dense = rk.dot(Ck.ldlt().solve(rk));
      graph::FixedDdResiduals fr;
      fr.add(g, grp, fixedDd, scratch);
      EXPECT_EQ(fr.count, int(keep.size()));
      EXPECT_NEAR(fr.chiSquare, dense, 1e-9 * std::max(1.0, dense));
    }
    ++groups;
  }
  EXPECT_GT(groups, 10);
}

TEST(FixedLabelRules, TheCallerSetsThePositionSigmaLimit) {
  // gss passes maxFixedPositionSigma_m (2 cm), gss-window windowMaxFixedPositionSigma_m (1.75 cm):
  // an epoch at a 1.82 cm 3-D sigma is fixed for the one and float for the other.
  const graph::GssmOptions o;
  const Eigen::Matrix3d cov = Eigen::Matrix3d::Identity() * 0.0105 * 0.0105;  // 3-D sigma 1.82 cm
  EXPECT_TRUE(graph::meetsFixedLabelRules(o, o.maxFixedPositionSigma_m, 6, 5, 5, 4.0f, cov));
  EXPECT_FALSE(graph::meetsFixedLabelRules(o, o.windowMaxFixedPositionSigma_m, 6, 5, 5, 4.0f, cov));
  EXPECT_TRUE(graph::meetsFixedLabelRules(o, o.windowMaxFixedPositionSigma_m, 6, 5, 5, 4.0f, cov * 0.9));
  EXPECT_FALSE(graph::meetsFixedLabelRules(o, o.maxFixedPositionSigma_m, 4, 5, 5, 4.0f, cov));  // 4 < minFixedDds satellites
  EXPECT_FALSE(graph::meetsFixedLabelRules(o, o.maxFixedPositionSigma_m, 6, 3, 5, 4.0f, cov));  // 3 of 5 DDs < 0.7
}

TEST(FixedLabelRules, OnlyRunsOfTheMinimumLengthKeepTheirLabel) {
  using V = std::vector<char>;
  const V passes = {1, 0, 1, 1, 0, 0, 1, 1, 1, 0, 1};
  EXPECT_EQ(graph::runsOfAtLeast(passes, 1), passes);
  EXPECT_EQ(graph::runsOfAtLeast(passes, 2), (V{0, 0, 1, 1, 0, 0, 1, 1, 1, 0, 0}));  // both ends' lone epochs too
  EXPECT_EQ(graph::runsOfAtLeast(passes, 3), (V{0, 0, 0, 0, 0, 0, 1, 1, 1, 0, 0}));
  EXPECT_EQ(graph::runsOfAtLeast(passes, 4), V(passes.size(), 0));
  EXPECT_EQ(graph::runsOfAtLeast(V{1, 1}, 2), (V{1, 1}));
  EXPECT_TRUE(graph::runsOfAtLeast(V{}, 2).empty());
}

TEST(FixedDdTest, TheSessionLevelScalesTheLimitAndAnIsolatedEpochFails) {
  const int dof = 10;
  const double median10 = gnss::chiSquareQuantile(0.5, dof), limit10 = gnss::chiSquareQuantile(0.999, dof);
  graph::FixedDdTest off(0.0);
  EXPECT_TRUE(off.passes({1e6, dof}));
  graph::FixedDdTest test(0.999);
  EXPECT_TRUE(test.passes({0.99 * limit10, dof}));
  EXPECT_FALSE(test.passes({1.01 * limit10, dof}));
  // Fewer than kMinObserved epochs: no level yet.
  for (int i = 0; i < graph::FixedDdTest::kMinObserved - 1; ++i) test.observe({3.0 * median10, dof});
  EXPECT_DOUBLE_EQ(test.level(), 1.0);
  // A session whose phase is three times noisier (in variance) than its sigma model.
  for (int i = 0; i < 100; ++i) test.observe({3.0 * median10, dof});
  EXPECT_NEAR(test.level(), 3.0, 0.2);  // histogram bins of 0.05 in log10
  EXPECT_TRUE(test.passes({2.5 * limit10, dof}));
  EXPECT_FALSE(test.passes({4.0 * limit10, dof}));
  // A quiet session's level stays 1 (the sigma model is not tightened).
  graph::FixedDdTest quiet(0.999);
  for (int i = 0; i < 100; ++i) quiet.observe({0.1 * median10, dof});
  EXPECT_DOUBLE_EQ(quiet.level(), 1.0);
}

TEST(FixedDdTest, AnEpochWithABiasedFixedPhaseIsLabelledFloat) {
  Prepared p;
  prepare(p, 120, false);
  // +-3 cm on L1 and L2 of G11, G14 and G19 at epochs 60-61 only: NLOS-like biases too short to
  // split their arcs and each below the post-fit test's 5 sigma, which the fixed DDs of those
  // epochs disagree on together.
  const double bias_m[3] = {0.03, -0.03, 0.03};
  for (std::size_t e = 60; e <= 61; ++e)
    for (int i = 0; i < 3; ++i) {
      rtk::SatelliteRecord& r = p.s.store.sats[p.s.store.epochs[e].firstSat + 2 + std::size_t(i)];
      for (int k = 0; k < 2; ++k) r.slot[k].roverPhase_cyc += bias_m[i] / r.wavelength_m(k);
    }
  p.forward = rtk::runPass(filterOptions(), p.s.store, p.arcs, rtk::PassDirection::Forward, nullptr,
                           rtk::TrajectoryDetail::Graph);
  auto labels = [&](double probability) {
    graph::GssmOptions go;
    go.arCovarianceScale = 1.0;  // white noise as modelled (see GssmSolver.ResolvesTrueIntegers...)
    go.fixedResidualTestP = probability;
    graph::GssmSolver solver(filterOptions(), go, p.s.store);
    std::vector<rtk::EpochStatus> out;
    for (const rtk::CombinedEpoch& c : solver.solve(p.forward, p.arcs)) out.push_back(c.status);
    return out;
  };
  const std::vector<rtk::EpochStatus> without = labels(0.0), with = labels(0.999);
  ASSERT_EQ(without.size(), 120u);
  ASSERT_EQ(with.size(), 120u);
  EXPECT_EQ(without[60], rtk::EpochStatus::Fixed);
  EXPECT_EQ(with[60], rtk::EpochStatus::Float);
  EXPECT_EQ(with[61], rtk::EpochStatus::Float);
  int fixedElsewhere = 0;
  for (std::size_t e = 0; e < with.size(); ++e)
    if (e != 60 && e != 61) fixedElsewhere += with[e] == rtk::EpochStatus::Fixed;
  EXPECT_GE(fixedElsewhere, 110);
}
