// The RTK filter: the factored Kalman update against the textbook formula, DD formation and
// convergence on a synthetic session (fixed integers equal the true DD integers, position at mm),
// reference-satellite switching, arcs and state bookkeeping.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/LU>

#include "gss/rtk/rtk_filter.h"
#include "gss/rtk/rtk_processor.h"
#include "gss/rtk/sd_measurement.h"
#include "gss/rtk/slip_detector.h"
#include "synthetic_session.h"

namespace gss::rtk {
namespace {

using test::SyntheticSession;

TEST(KalmanUpdate, MatchesTextbookFormula) {
  std::mt19937 rng(7);
  std::normal_distribution<double> nd;
  const int n = 6, m = 4;
  Eigen::MatrixXd A(n, n), H(m, n), B(m, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = nd(rng);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) H(i, j) = nd(rng);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) B(i, j) = nd(rng);
  const Eigen::MatrixXd P0 = A * A.transpose() + Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd R = 0.1 * B * B.transpose() + 0.01 * Eigen::MatrixXd::Identity(m, m);
  Eigen::VectorXd x0(n), v(m);
  for (int i = 0; i < n; ++i) x0[i] = nd(rng);
  for (int i = 0; i < m; ++i) v[i] = nd(rng);

  // Textbook: K = P H^T (H P H^T + R)^-1, x+ = x + K v, P+ = (I - K H) P.
  const Eigen::MatrixXd K = P0 * H.transpose() * (H * P0 * H.transpose() + R).inverse();
  const Eigen::VectorXd xRef = x0 + K * v;
  const Eigen::MatrixXd PRef = (Eigen::MatrixXd::Identity(n, n) - K * H) * P0;

  Eigen::VectorXd x = x0;
  Eigen::MatrixXd P = P0;
  RtkFilter::KalmanWorkspace ws;
  ASSERT_TRUE(RtkFilter::kalmanUpdate(x, P, v, H, R, ws));
  EXPECT_LT((x - xRef).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((P - PRef).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(KalmanUpdate, RejectsIndefiniteInnovationCovariance) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2), v = Eigen::VectorXd::Ones(1);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(2, 2), H = Eigen::MatrixXd::Ones(1, 2), R = -Eigen::MatrixXd::Ones(1, 1);
  RtkFilter::KalmanWorkspace ws;
  EXPECT_FALSE(RtkFilter::kalmanUpdate(x, P, v, H, R, ws));
  EXPECT_EQ(x, Eigen::VectorXd::Zero(2));
}

RtkOptions staticOptions() {
  RtkOptions o;
  o.positionModel = PositionModel::Static;
  o.arMode = ArMode::Continuous;
  o.slipDoppler_cyc = 0;
  return o;
}

/** Checks every fixed DD integer of the pass against the truth; returns the number checked. */
int checkFixedIntegers(const SyntheticSession& s, const FilterTrajectory& t) {
  int n = 0;
  for (const FixedAmbiguity& f : t.fixes) {
    EXPECT_EQ(f.value_cyc, s.ddInteger(f.sat.prn, f.ref.prn, f.slot)) << f.sat.toString() << "-" << f.ref.toString();
    ++n;
  }
  return n;
}

TEST(SdPhaseVariance, ElevationModelPlusTheRoversCn0Term) {
  RtkOptions o;
  o.phaseErrorA_m = 0.003;
  o.phaseErrorB_m = 0.004;
  SatelliteRecord r;
  r.sat = gnss::SatId(gnss::GnssSystem::GPS, 5);
  r.el_rad = float(30.0 * gnss::kDegToRad);
  const double sinEl = std::sin(double(r.el_rad));  // ~0.5 (the record keeps a float)
  const double el = 2.0 * (0.003 * 0.003 + 0.004 * 0.004 / (sinEl * sinEl));
  r.roverCn0_dBHz = 30;
  o.cn0DeficitWeight = 0;  // the relative term apart (below)
  EXPECT_NEAR(sdPhaseVariance_m2(o, r), el, 1e-12);  // off by default
  o.snrErrorFactor_m = 0.002;
  o.snrMax_dBHz = 50.0;
  EXPECT_NEAR(sdPhaseVariance_m2(o, r), el + 0.002 * 0.002 * 100.0, 1e-12);  // 20 dB below snrMax: x 10^2
  r.roverCn0_dBHz = 52;
  EXPECT_NEAR(sdPhaseVariance_m2(o, r), el, 1e-12);  // above snrMax: nothing
  r.roverCn0_dBHz = 0;
  EXPECT_NEAR(sdPhaseVariance_m2(o, r), el, 1e-12);  // no C/N0 in the data
  r.roverCn0_dBHz = 40;
  r.sat = gnss::SatId(gnss::GnssSystem::GLONASS, 3);
  const double f = o.glonassErrorFactor;
  EXPECT_NEAR(sdPhaseVariance_m2(o, r), f * f * (el + 0.002 * 0.002 * 10.0), 1e-12);
  // The relative C/N0 factor multiplies the whole variance; its deficit of 0 (no assignCn0Deficits) adds nothing.
  r.roverCn0Deficit_dB = 10;
  o.cn0DeficitWeight = 1.0;
  o.cn0DeficitFree_dB = 4.0;
  EXPECT_NEAR(sdPhaseVariance_m2(o, r), f * f * (el + 0.002 * 0.002 * 10.0) * std::pow(10.0, 0.6), 1e-12);
}

TEST(Cn0Deficit, RelativeToTheEpochsStrongestSatelliteAtTheZenith) {
  // Three satellites of one epoch: a direct one at 90 deg (49 dB-Hz), a direct one at 30 deg whose
  // 43 dB-Hz is what the 12 dB slope expects there, and a reflected one at 30 deg 9 dB weaker; one
  // without C/N0. Attenuating the whole epoch alike (a canyon) must not change the deficits.
  std::vector<SatelliteRecord> recs(4);
  const double els_deg[] = {90.0, 30.0, 30.0, 60.0};
  const uint8_t cn0[] = {49, 43, 34, 0};
  for (int i = 0; i < 4; ++i) {
    recs[std::size_t(i)].el_rad = float(els_deg[i] * gnss::kDegToRad);
    recs[std::size_t(i)].roverCn0_dBHz = cn0[i];
  }
  assignCn0Deficits(recs.data(), recs.data() + recs.size(), 12.0);
  EXPECT_EQ(recs[0].roverCn0Deficit_dB, 0);
  EXPECT_EQ(recs[1].roverCn0Deficit_dB, 0);
  EXPECT_EQ(recs[2].roverCn0Deficit_dB, 9);
  EXPECT_EQ(recs[3].roverCn0Deficit_dB, 0);  // no C/N0: no deficit
  for (SatelliteRecord& r : recs)
    if (r.roverCn0_dBHz) r.roverCn0_dBHz = uint8_t(r.roverCn0_dBHz - 6);
  assignCn0Deficits(recs.data(), recs.data() + recs.size(), 12.0);
  EXPECT_EQ(recs[1].roverCn0Deficit_dB, 0);
  EXPECT_EQ(recs[2].roverCn0Deficit_dB, 9);
  // Without the slope the low direct satellite counts as 6 dB weak.
  assignCn0Deficits(recs.data(), recs.data() + recs.size(), 0.0);
  EXPECT_EQ(recs[1].roverCn0Deficit_dB, 6);

  RtkOptions o;  // default free band 4 dB; the filter's weight is 0 by default (the graph's is 1)
  EXPECT_DOUBLE_EQ(cn0DeficitVarianceFactor(o, recs[2]), 1.0);
  o.cn0DeficitWeight = 1.0;
  EXPECT_DOUBLE_EQ(cn0DeficitVarianceFactor(o, recs[0]), 1.0);
  EXPECT_NEAR(cn0DeficitVarianceFactor(o, recs[1]), std::pow(10.0, 0.2), 1e-12);  // 6 - 4 dB
  recs[1].roverCn0Deficit_dB = 4;
  EXPECT_DOUBLE_EQ(cn0DeficitVarianceFactor(o, recs[1]), 1.0);  // inside the free band
  o.cn0DeficitWeight = 0;
  EXPECT_DOUBLE_EQ(cn0DeficitVarianceFactor(o, recs[2]), 1.0);  // off
}

TEST(RtkFilter, ConvergesAndFixesTrueIntegersOnSyntheticSession) {
  SyntheticSession s = SyntheticSession::standard();
  s.codeNoise_m = 0.3;
  s.phaseNoise_m = 0.002;
  s.build(60, [](int, int) { return true; });
  const RtkOptions o = staticOptions();
  SlipDetector d(o);
  const auto arcs = d.run(s.store);
  FilterStats st;
  const FilterTrajectory t = runPass(o, s.store, arcs, PassDirection::Forward, &st);
  ASSERT_EQ(t.epochs.size(), 60u);
  EXPECT_GT(t.fixRate(), 0.9);
  EXPECT_GT(checkFixedIntegers(s, t), 100);
  const TrajectoryEpoch& last = t.epochs.back();
  ASSERT_EQ(last.status, EpochStatus::Fixed);
  EXPECT_LT((last.fixedPosition() - s.rover).norm(), 0.005);
  // DDs: 6 phase + 6 code per slot against the highest satellite (G03, 75 deg).
  EXPECT_EQ(last.numDd, 24);
  for (uint32_t k = last.firstDd; k < last.firstDd + last.numDd; ++k) EXPECT_EQ(t.dds[k].ref.prn, 3);
  EXPECT_EQ(last.numSats, 7);
  EXPECT_EQ(last.numBias, 14);
}

TEST(RtkFilter, ReferenceSwitchKeepsIntegersAndPosition) {
  SyntheticSession s = SyntheticSession::standard();
  s.phaseNoise_m = 0.001;
  s.codeNoise_m = 0.2;
  // The reference (G03, highest) sets at epoch 30; G07 (55 deg) takes over.
  s.build(60, [](int e, int i) { return !(i == 0 && e >= 30); });
  const RtkOptions o = staticOptions();
  SlipDetector d(o);
  const auto arcs = d.run(s.store);
  const FilterTrajectory t = runPass(o, s.store, arcs, PassDirection::Forward);
  checkFixedIntegers(s, t);
  const TrajectoryEpoch& e29 = t.epochs[29];
  const TrajectoryEpoch& e31 = t.epochs[31];
  EXPECT_EQ(t.dds[e29.firstDd].ref.prn, 3);
  EXPECT_EQ(t.dds[e31.firstDd].ref.prn, 7);
  ASSERT_EQ(e31.status, EpochStatus::Fixed);
  EXPECT_LT((e31.fixedPosition() - s.rover).norm(), 0.005);
  // G03's biases are removed after the outage limit: 12 bias states remain.
  EXPECT_EQ(t.epochs.back().numBias, 12);
}

TEST(RtkFilter, BackwardPassAgreesWithForward) {
  SyntheticSession s = SyntheticSession::standard();
  s.codeNoise_m = 0.3;
  s.phaseNoise_m = 0.002;
  s.build(40, [](int e, int i) { return !(i == 5 && e < 10); });  // G24 rises late
  const RtkOptions o = staticOptions();
  SlipDetector d(o);
  const auto arcs = d.run(s.store);
  const FilterTrajectory f = runPass(o, s.store, arcs, PassDirection::Forward);
  const FilterTrajectory b = runPass(o, s.store, arcs, PassDirection::Backward);
  ASSERT_EQ(b.epochs.front().storeEpoch, 39u);
  ASSERT_EQ(b.epochs.back().storeEpoch, 0u);
  checkFixedIntegers(s, b);
  EXPECT_EQ(b.epochs.back().status, EpochStatus::Fixed);
  EXPECT_LT((b.epochs.back().fixedPosition() - s.rover).norm(), 0.005);
  EXPECT_LT((f.epochs.back().fixedPosition() - b.epochs.back().fixedPosition()).norm(), 0.005);
}

TEST(RtkFilter, StartsOnlyFromAVerifiedSpp) {
  SyntheticSession s = SyntheticSession::standard();
  s.codeNoise_m = 0.3;
  s.phaseNoise_m = 0.002;
  s.build(40, [](int, int) { return true; });
  // The first five SPPs are unverifiable (as many satellites as unknowns; an NLOS pseudorange can
  // then move them by up to kilometres, here 20 m, inside the gates): the filter waits for a
  // redundant one instead of starting there.
  for (int e = 0; e < 5; ++e) {
    s.store.epochs[std::size_t(e)].sppRedundant = false;
    s.store.epochs[std::size_t(e)].sppPosition_m = s.rover + Eigen::Vector3d(12.0, -8.0, 14.0);
  }
  const RtkOptions o = staticOptions();
  SlipDetector d(o);
  const auto arcs = d.run(s.store);
  const FilterTrajectory t = runPass(o, s.store, arcs, PassDirection::Forward);
  ASSERT_EQ(t.epochs.size(), 40u);
  for (int e = 0; e < 5; ++e) EXPECT_EQ(t.epochs[std::size_t(e)].status, EpochStatus::None) << e;
  EXPECT_NE(t.epochs[5].status, EpochStatus::None);
  ASSERT_EQ(t.epochs.back().status, EpochStatus::Fixed);
  EXPECT_LT((t.epochs.back().fixedPosition() - s.rover).norm(), 0.005);
}

TEST(RtkFilter, SlipResetsOnlyThatSatellitesBiases) {
  SyntheticSession s = SyntheticSession::standard();
  s.phaseNoise_m = 0.001;
  s.codeNoise_m = 0.2;
  s.build(40, [](int, int) { return true; });
  // 3 cycles on L2 of G19 at epoch 20, flagged by LLI.
  for (std::size_t e = 20; e < s.store.size(); ++e) {
    SatelliteRecord& r = s.store.sats[s.store.epochs[e].firstSat + 4];
    r.slot[1].roverPhase_cyc += 3;
    if (e == 20) r.slot[1].lli = 1;
  }
  for (auto& sat : s.sats)
    if (sat.prn == 19) sat.n2r += 3;  // truth after the slip (checked on late fixes only)
  const RtkOptions o = staticOptions();
  SlipDetector d(o);
  const auto arcs = d.run(s.store);
  FilterStats st;
  const FilterTrajectory t = runPass(o, s.store, arcs, PassDirection::Forward, &st);
  // LLI flags L2; the geometry-free jump (3 L2 cycles) cannot tell the slot and restarts L1 too.
  EXPECT_EQ(st.biasResets, 2u);
  EXPECT_EQ(arcs.size(), 7u * 2 + 2);
  const TrajectoryEpoch& last = t.epochs.back();
  ASSERT_EQ(last.status, EpochStatus::Fixed);
  for (uint32_t k = last.firstFix; k < last.firstFix + last.numFix; ++k) {
    const FixedAmbiguity& f = t.fixes[k];
    EXPECT_EQ(f.value_cyc, s.ddInteger(f.sat.prn, f.ref.prn, f.slot));
  }
  EXPECT_LT((last.fixedPosition() - s.rover).norm(), 0.005);
}


TEST(RtkFilter, FixedStateResidualTestKeepsRightFixesAndJudgesEveryRow) {
  // Clean data: the right integers leave every DD residual at the fixed state within 4 sigmas, so
  // the test changes nothing; a limit far below the noise rejects every set (each partial set too),
  // which shows the residuals are those of the fixed state, not the float post-fit ones.
  SyntheticSession s = SyntheticSession::standard();
  s.codeNoise_m = 0.3;
  s.phaseNoise_m = 0.002;
  s.build(40, [](int, int) { return true; });
  auto run = [&](double k, FilterStats& st) {
    RtkOptions o = staticOptions();
    o.arFixedResidualSigmaFactor = k;
    SlipDetector d(o);
    return runPass(o, s.store, d.run(s.store), PassDirection::Forward, &st);
  };
  FilterStats off, on, tiny;
  const FilterTrajectory tOff = run(0, off), tOn = run(4, on), tTiny = run(1e-3, tiny);
  EXPECT_GT(off.fixedEpochs, 30u);
  EXPECT_EQ(on.fixedEpochs, off.fixedEpochs);
  EXPECT_EQ(on.fixResidualExclusions, 0u);
  EXPECT_GT(checkFixedIntegers(s, tOn), 100);
  for (std::size_t e = 0; e < tOn.epochs.size(); ++e) {
    if (tOn.epochs[e].status != EpochStatus::Fixed) continue;
    EXPECT_LT((tOn.epochs[e].fixedPosition() - tOff.epochs[e].fixedPosition()).norm(), 1e-9);
  }
  EXPECT_EQ(tiny.fixedEpochs, 0u);
  EXPECT_GT(tiny.fixResidualExclusions, 0u);
  EXPECT_EQ(tiny.floatEpochs, off.floatEpochs);
}

/** A rover that moved 150 m during a 20 s outage, after which no SPP is verifiable: the filter's
 *  prediction sits where the rover was, with a position sigma of ~50 m from the dynamics model. */
SyntheticSession roverMovedDuringOutage() {
  SyntheticSession before = SyntheticSession::standard(), after = before;
  before.codeNoise_m = after.codeNoise_m = 0.3;
  before.phaseNoise_m = after.phaseNoise_m = 0.002;
  after.rover = before.rover + gnss::ecefToEnuRotation(gnss::ecefToGeodetic(before.rover)).transpose() *
                                   Eigen::Vector3d(120.0, -90.0, 0.0);
  auto visible = [](int e, int) { return e < 20 || e >= 40; };
  before.build(80, visible);
  after.build(80, visible);
  SyntheticSession s = before;
  s.store.sats.clear();
  for (std::size_t e = 0; e < s.store.size(); ++e) {
    const SyntheticSession& from = e < 40 ? before : after;
    EpochRecord& rec = s.store.epochs[e];
    const EpochRecord& src = from.store.epochs[e];
    rec.firstSat = uint32_t(s.store.sats.size());
    s.store.sats.insert(s.store.sats.end(), from.store.begin(e), from.store.end(e));
    if (e >= 40) {
      rec.sppRedundant = false;  // no restart from SPP (RtkOptions::resetWhenLost)
      rec.sppPosition_m = src.sppPosition_m;
    }
  }
  s.rover = after.rover;
  return s;
}

TEST(RtkFilter, CodeGateWidensWithThePredictedPositionSigmaAfterAnOutage) {
  SyntheticSession s = roverMovedDuringOutage();
  RtkOptions o;
  o.arMode = ArMode::Continuous;
  o.slipDoppler_cyc = 0;
  SlipDetector d(o);
  const auto arcs = d.run(s.store);
  // The fixed 30 m gate alone rejects every code DD against the stale prediction, for good.
  o.codeGatePositionSigmas = 0;
  const FilterTrajectory stuck = runPass(o, s.store, arcs, PassDirection::Forward);
  ASSERT_FALSE(stuck.epochs.empty());
  const TrajectoryEpoch& stuckLast = stuck.epochs.back();
  EXPECT_TRUE(stuckLast.storeEpoch < 40 || stuckLast.status == EpochStatus::None ||
              (stuckLast.bestPosition() - s.rover).norm() > 20.0);
  // Ten sigmas of the predicted DD uncertainty let the code in: the filter re-converges and fixes.
  o.codeGatePositionSigmas = 10;
  const FilterTrajectory t = runPass(o, s.store, arcs, PassDirection::Forward);
  ASSERT_EQ(t.epochs.back().storeEpoch, 79u);
  const TrajectoryEpoch& last = t.epochs.back();
  ASSERT_EQ(last.status, EpochStatus::Fixed);
  EXPECT_LT((last.fixedPosition() - s.rover).norm(), 0.01);
  checkFixedIntegers(s, t);
}

/** Runs `f` over epochs 0..last; returns what the last epoch added (its epoch, DDs, biases). */
FilterTrajectory processThrough(RtkFilter& f, std::size_t last) {
  FilterTrajectory t;
  for (std::size_t e = 0; e <= last; ++e) {
    t = FilterTrajectory{};
    f.process(e, t);
  }
  return t;
}

TEST(RtkFilter, PhaseRowFarOutsideItsPredictedSigmaIsGated) {
  // A converged filter; at epoch 30 one satellite's phase on both frequencies jumps by 0.5 m (an
  // NLOS onset: the same metres on every frequency, so the geometry-free and MW tests stay quiet).
  // 0.5 m is far inside the 5 m gate but, with a quiet dynamics model (0.01 m/s^2: the rover is
  // static), tens of sigmas of the predicted innovation.
  SyntheticSession s = SyntheticSession::standard();
  s.build(40, [](int, int) { return true; });
  const std::size_t k = s.store.epochs[30].firstSat + 3;
  const gnss::SatId jumped = s.store.sats[k].sat;
  for (std::size_t e = 30; e < 40; ++e)
    for (SatelliteRecord* r = s.store.begin(e); r != s.store.end(e); ++r)
      if (r->sat == jumped)
        for (int f = 0; f < s.store.numFrequencies; ++f) r->slot[f].roverPhase_cyc += 0.5 / r->wavelength_m(f);
  RtkOptions o;
  o.arMode = ArMode::Off;
  o.slipDoppler_cyc = 0;
  o.accelNoiseH_mps2 = o.accelNoiseV_mps2 = 0.01;
  const auto arcs = SlipDetector(o).run(s.store);
  ASSERT_EQ(s.store.find(30, jumped)->slot[0].arcId, s.store.find(29, jumped)->slot[0].arcId);  // no slip seen
  const auto rejectedAt30 = [&](double sigmas) {
    RtkOptions oo = o;
    oo.phaseGateSigmas = sigmas;
    RtkFilter f(oo, s.store);
    const FilterTrajectory t = processThrough(f, 30);
    int rejected = 0, phaseRows = 0;
    for (const DdRecord& r : t.dds) {
      if (!r.phase || r.doppler) continue;
      ++phaseRows;
      rejected += r.rejected && (r.sat == jumped || r.ref == jumped);
    }
    EXPECT_GT(phaseRows, 4);
    return rejected;
  };
  EXPECT_EQ(rejectedAt30(0.0), 0);  // the absolute 5 m gate alone lets it in
  EXPECT_GE(rejectedAt30(8.0), 1);
}

TEST(RtkFilter, InnovationTestCatchesAJumpTheRestartedBiasesWouldAbsorb) {
  // Five satellites; at epoch 30 every arc restarts (LLI on all), and from epoch 31 one satellite's
  // phase is 3 m longer on both frequencies (an NLOS onset: no LLI, no geometry-free jump). The
  // new biases carry the position only through the phase changes since epoch 30, with one DD of
  // redundancy per frequency: the post-fit test, dividing by the rows' own sigmas, sees residuals
  // of millimetres while the position moves by metres. Row by row every phase row's w-statistic
  // is ~100 (no row is identified); the satellite's two phase rows together are.
  SyntheticSession s = SyntheticSession::standard();
  s.phaseNoise_m = 0.002;
  s.codeNoise_m = 0.3;
  s.build(40, [](int, int i) { return i < 5; });
  const gnss::SatId jumped = s.store.sats[s.store.epochs[31].firstSat + 2].sat;
  for (std::size_t e = 30; e < s.store.size(); ++e)
    for (SatelliteRecord* r = s.store.begin(e); r != s.store.end(e); ++r)
      for (int f = 0; f < s.store.numFrequencies; ++f) {
        if (e == 30) r->slot[f].lli = 1;
        if (e >= 31 && r->sat == jumped) r->slot[f].roverPhase_cyc += 3.0 / r->wavelength_m(f);
      }
  RtkOptions o;
  o.arMode = ArMode::Off;
  o.slipDoppler_cyc = 0;
  const auto arcs = SlipDetector(o).run(s.store);
  ASSERT_EQ(s.store.find(31, jumped)->slot[0].arcId, s.store.find(30, jumped)->slot[0].arcId);  // no slip seen
  const auto errorAt31 = [&](double alpha, FilterStats& st) {
    RtkOptions oo = o;
    oo.innovationTestAlpha = alpha;
    RtkFilter f(oo, s.store);
    const FilterTrajectory t = processThrough(f, 31);
    st = f.stats();
    EXPECT_EQ(t.epochs.back().status, EpochStatus::Float);
    return (t.epochs.back().floatPosition() - s.rover).norm();
  };
  FilterStats off, on;
  const double errorOff = errorAt31(0.0, off), errorOn = errorAt31(1e-5, on);
  EXPECT_EQ(off.innovationTestRemovals, 0u);
  EXPECT_GT(errorOff, 1.0);
  EXPECT_EQ(on.innovationTestRemovals, 1u);
  EXPECT_EQ(on.postfitResets, 2u);  // both slots of the jumped satellite restart
  EXPECT_LT(errorOn, 0.5 * errorOff);
  std::printf("position error at the jump: %.3f m without the innovation test, %.3f m with it (%zu removals)\n",
              errorOff, errorOn, on.innovationTestRemovals);
}

/** Rover Doppler of a static rover: -lambda D = e.(v_s - v_r) + c (dtr_dot - dts_dot) + Sagnac rate, with
 *  satellites moving at ~3 km/s and clock drifts, so a sign error in any term shows as m/s of velocity. */
void addStaticRoverDoppler(SyntheticSession& s, double rxDrift_mps) {
  int k = 0;
  for (SatelliteRecord& r : s.store.sats) {
    ++k;
    r.satVel_mps = Eigen::Vector3d(2900.0 * std::cos(0.7 * k), -1800.0 + 500.0 * k, 1200.0 * std::sin(1.3 * k));
    r.satClockDrift_sps = 1e-11 * (k - 3);
    const Eigen::Vector3d e = (r.satPos_m - s.rover).normalized();
    const double sagnac = gnss::kOmegaEarthGps_radps / gnss::kSpeedOfLight_mps *
                          (r.satVel_mps.x() * s.rover.y() - r.satVel_mps.y() * s.rover.x());
    const double rangeRate = e.dot(r.satVel_mps) + rxDrift_mps - gnss::kSpeedOfLight_mps * r.satClockDrift_sps + sagnac;
    r.slot[0].roverDoppler_Hz = float(-rangeRate / r.wavelength_m(0));
  }
}

TEST(RtkFilter, DopplerRowsMeasureTheVelocityFromTheFirstEpoch) {
  SyntheticSession s = SyntheticSession::standard();
  s.build(3, [](int, int) { return true; });
  addStaticRoverDoppler(s, 0.3);  // the session's rover clock drifts 0.3 m/s
  RtkOptions o;
  o.arMode = ArMode::Off;
  o.dopplerSigma_mps = 0.05;
  SlipDetector(o).run(s.store);  // arcs
  RtkFilter with(o, s.store);
  o.dopplerSigma_mps = 0;
  RtkFilter without(o, s.store);
  FilterTrajectory t1, t2;
  with.process(0, t1);
  without.process(0, t2);
  const Eigen::Vector3d v = with.state().segment<3>(3);
  EXPECT_LT(v.norm(), 0.02);  // static rover; 6 DD Doppler rows of 0.05-0.1 m/s
  EXPECT_LT(std::sqrt(with.covariance().block<3, 3>(3, 3).trace()), 0.2);
  EXPECT_GT(std::sqrt(without.covariance().block<3, 3>(3, 3).trace()), 5.0);  // the 10 m/s prior
  // The rows are recorded as Doppler DDs against one reference for all systems.
  int doppler = 0;
  for (const DdRecord& r : t1.dds) doppler += r.doppler;
  EXPECT_EQ(doppler, 6);
}

TEST(RtkFilter, WithoutDopplerTheVelocityDecaysInAStretchWithoutDds) {
  // One satellite only for epochs [10, 30): no DD, the filter predicts through 20 s. Without Doppler
  // rows the velocity is Gauss-Markov (tau 5 s) and its uncertainty stops feeding the position's
  // (a random walk makes the position sigma grow as t^1.5, the decaying velocity about as t^0.5).
  SyntheticSession s = SyntheticSession::standard();
  s.build(40, [](int e, int i) { return e < 10 || e >= 30 || i == 0; });
  RtkOptions o;
  o.arMode = ArMode::Off;
  o.resetPositionSigma_m = 0;  // the growth itself (the restart from SPP: the next test)
  SlipDetector(o).run(s.store);
  const auto positionSigmaAtTheEnd = [&](double tau_s, bool doppler) {
    RtkOptions oo = o;
    oo.velocityTimeConstantWithoutDoppler_s = tau_s;
    oo.dopplerSigma_mps = doppler ? 0.05 : 0.0;
    RtkFilter f(oo, s.store);
    FilterTrajectory t;
    for (std::size_t e = 0; e < 30; ++e) f.process(e, t);  // epoch 29: the 20th without a DD
    return std::sqrt(f.covariance().block<3, 3>(0, 0).trace());
  };
  const double randomWalk = positionSigmaAtTheEnd(0.0, false), damped = positionSigmaAtTheEnd(5.0, false);
  EXPECT_LT(damped, 0.5 * randomWalk) << damped << " vs " << randomWalk;
  // Once a pass has formed a Doppler row the velocity is a random walk again: the same numbers.
  addStaticRoverDoppler(s, 0.3);
  EXPECT_DOUBLE_EQ(positionSigmaAtTheEnd(5.0, true), positionSigmaAtTheEnd(0.0, true));
}

TEST(RtkFilter, WithoutDopplerALargePositionSigmaRestartsFromTheSpp) {
  // The stretch of the test above: 20 s without a DD. Once the predicted position sigma exceeds
  // resetPositionSigma_m, position and velocity restart from the epoch's SPP (RTKLIB's udpos), only
  // in a pass without Doppler rows unless resetPositionWithoutDopplerOnly is off.
  SyntheticSession s = SyntheticSession::standard();
  s.build(40, [](int e, int i) { return e < 10 || e >= 30 || i == 0; });
  RtkOptions o;
  o.arMode = ArMode::Off;
  o.velocityTimeConstantWithoutDoppler_s = 0;
  o.resetPositionSigma_m = 5.0;
  SlipDetector(o).run(s.store);
  struct End {
    std::size_t resets;
    Eigen::Vector3d position;
    double sigma_m;
  };
  const auto runTo29 = [&](const RtkOptions& oo) {
    RtkFilter f(oo, s.store);
    FilterTrajectory t;
    for (std::size_t e = 0; e < 30; ++e) f.process(e, t);  // epoch 29: the 20th without a DD
    return End{f.stats().largeVarianceResets, f.state().head<3>(),
               std::sqrt(f.covariance().block<3, 3>(0, 0).trace() / 3.0)};
  };
  const End reset = runTo29(o);
  EXPECT_GT(reset.resets, 0u);
  const Eigen::Vector3d spp = s.store.epochs[29].sppPosition_m;  // the synthetic SPP: 4 m off
  EXPECT_LT((reset.position - spp).norm(), 1.0);
  EXPECT_LT(reset.sigma_m, 5.0 * 1.5);
  RtkOptions off = o;
  off.resetPositionSigma_m = 0;
  const End grown = runTo29(off);
  EXPECT_EQ(grown.resets, 0u);
  EXPECT_GT(grown.sigma_m, 5.0 * 3);
  EXPECT_GT((grown.position - spp).norm(), 1.0);  // the prediction, not the SPP
  // A pass with Doppler rows keeps its prediction, unless the restart is asked for with Doppler too.
  addStaticRoverDoppler(s, 0.3);
  RtkOptions doppler = o;
  doppler.dopplerSigma_mps = 0.05;
  EXPECT_EQ(runTo29(doppler).resets, 0u);
  doppler.resetPositionWithoutDopplerOnly = false;
  EXPECT_GT(runTo29(doppler).resets, 0u);
}

TEST(RtkFilter, WithoutDopplerTheCodeWeightStaysAtItsOwnRatio) {
  // After eratio_init_epochs the code rows take codePhaseRatioConverged x the phase sigma once the
  // pass has Doppler rows, codePhaseRatioWithoutDoppler until then (the same DD: same satellites).
  SyntheticSession s = SyntheticSession::standard();
  s.build(8, [](int, int) { return true; });
  RtkOptions o;
  o.arMode = ArMode::Off;
  o.codeRatioInitEpochs = 3;
  o.codePhaseRatio = 300;
  o.codePhaseRatioConverged = 3000;
  o.codePhaseRatioWithoutDoppler = 1000;
  SlipDetector(o).run(s.store);
  const auto codeOverPhaseSigma = [&](const RtkOptions& oo, std::size_t epoch) {
    RtkFilter f(oo, s.store);
    FilterTrajectory t;
    for (std::size_t e = 0; e <= epoch; ++e) {
      t = FilterTrajectory{};
      f.process(e, t);
    }
    double phase = 0, code = 0;
    for (const DdRecord& r : t.dds)
      if (!r.doppler && r.slot == 0 && r.sat.prn == t.dds.front().sat.prn && r.sat.sys == t.dds.front().sat.sys)
        (r.phase ? phase : code) = r.sigma_m;
    EXPECT_GT(phase, 0);
    return code / phase;
  };
  EXPECT_NEAR(codeOverPhaseSigma(o, 2), 300, 1e-3);   // a fresh filter converges on code
  EXPECT_NEAR(codeOverPhaseSigma(o, 6), 1000, 1e-2);  // no Doppler in this pass
  RtkOptions off = o;
  off.codePhaseRatioWithoutDoppler = 0;  // 0: the converged ratio always
  EXPECT_NEAR(codeOverPhaseSigma(off, 6), 3000, 1e-2);
  addStaticRoverDoppler(s, 0.3);
  RtkOptions doppler = o;
  doppler.dopplerSigma_mps = 0.05;
  EXPECT_NEAR(codeOverPhaseSigma(doppler, 6), 3000, 1e-2);
}

TEST(RtkFilter, DopplerOutlierIsRemovedByThePostfitTest) {
  SyntheticSession s = SyntheticSession::standard();
  s.build(2, [](int, int) { return true; });
  addStaticRoverDoppler(s, 0.3);
  s.store.sats[4].slot[0].roverDoppler_Hz += 20.0f;  // ~3.8 m/s on one satellite
  RtkOptions o;
  o.arMode = ArMode::Off;
  o.dopplerSigma_mps = 0.05;
  SlipDetector(o).run(s.store);
  RtkFilter f(o, s.store);
  FilterTrajectory t;
  f.process(0, t);
  EXPECT_LT(f.state().segment<3>(3).norm(), 0.05);
  int rejectedOrOff = 0;  // G19's row left the update (the post-fit test removes it)
  for (const DdRecord& r : t.dds) rejectedOrOff += r.doppler && r.sat.prn == 19 && (r.rejected || r.residual_m == 0);
  EXPECT_EQ(rejectedOrOff, 1);
}

}  // namespace
}  // namespace gss::rtk
