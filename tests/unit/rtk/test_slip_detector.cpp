// Slip detectors on a synthetic session: LLI, geometry-free (single-frequency slip, same cycles on
// both frequencies), Melbourne-Wubbena (77:60 slip the geometry-free test cannot see), Doppler, and
// no false alarm on common-mode phase steps (wind-up) thanks to the median removal.
#include <gtest/gtest.h>

#include "gss/rtk/slip_detector.h"
#include "synthetic_session.h"

namespace gss::rtk {
namespace {

using test::SyntheticSession;

SyntheticSession cleanSession(int epochs = 30) {
  SyntheticSession s = SyntheticSession::standard();
  s.build(epochs, [](int, int) { return true; });
  return s;
}

SatelliteRecord& rec(SyntheticSession& s, int epoch, int satIndex) {
  return s.store.sats[s.store.epochs[std::size_t(epoch)].firstSat + std::size_t(satIndex)];
}

/** Adds dn cycles to the rover phase of slot k of satellite i from `epoch` on. */
void addSlip(SyntheticSession& s, int fromEpoch, int satIndex, int k, double dn) {
  for (std::size_t e = std::size_t(fromEpoch); e < s.store.size(); ++e) rec(s, int(e), satIndex).slot[k].roverPhase_cyc += dn;
}

RtkOptions options() {
  RtkOptions o;
  o.slipDoppler_cyc = 0;  // no Doppler in these sessions unless a test adds it
  return o;
}

TEST(SlipDetector, CleanSessionHasOneArcPerSatelliteAndSlot) {
  SyntheticSession s = cleanSession();
  SlipDetector d(options());
  const auto arcs = d.run(s.store);
  EXPECT_EQ(arcs.size(), s.sats.size() * 2);
  for (const auto& a : arcs) {
    EXPECT_EQ(a.firstEpoch, 0u);
    EXPECT_EQ(a.lastEpoch, 29u);
    EXPECT_EQ(a.startCause, kArcFirst);
  }
}

TEST(SlipDetector, LliStartsNewArc) {
  SyntheticSession s = cleanSession();
  rec(s, 12, 2).slot[1].lli = 1;  // no phase jump at all: only the flag tells
  SlipDetector d(options());
  const auto arcs = d.run(s.store);
  EXPECT_EQ(arcs.size(), s.sats.size() * 2 + 1);
  EXPECT_TRUE(rec(s, 12, 2).slot[1].arcStartCause & kArcLli);
  EXPECT_NE(rec(s, 12, 2).slot[1].arcId, rec(s, 11, 2).slot[1].arcId);
  EXPECT_EQ(rec(s, 12, 2).slot[0].arcId, rec(s, 11, 2).slot[0].arcId);  // L1 untouched
  EXPECT_EQ(d.counts().lli, 1u);
}

TEST(SlipDetector, SingleFrequencySlipWithoutLliCaughtByGeometryFree) {
  SyntheticSession s = cleanSession();
  addSlip(s, 15, 4, 0, 1.0);  // one L1 cycle: GF jumps 19 cm
  SlipDetector d(options());
  d.run(s.store);
  EXPECT_TRUE(rec(s, 15, 4).slot[0].arcStartCause & kArcGeometryFree);
  EXPECT_TRUE(rec(s, 15, 4).slot[1].arcStartCause & kArcGeometryFree);  // both slots restart
  EXPECT_EQ(rec(s, 15, 3).slot[0].arcStartCause, 0);                    // other satellites not
  EXPECT_EQ(rec(s, 16, 4).slot[0].arcStartCause, 0);                    // one step only
}

TEST(SlipDetector, SameCyclesOnBothFrequenciesCaughtByGeometryFree) {
  SyntheticSession s = cleanSession();
  addSlip(s, 10, 1, 0, 1.0);
  addSlip(s, 10, 1, 1, 1.0);  // GF step lambda1 - lambda2 = -5.4 cm; MW unchanged
  SlipDetector d(options());
  d.run(s.store);
  EXPECT_TRUE(rec(s, 10, 1).slot[0].arcStartCause & kArcGeometryFree);
  EXPECT_FALSE(rec(s, 10, 1).slot[0].arcStartCause & kArcMw);
}

TEST(SlipDetector, GeometryFreeInvariantSlipCaughtByMelbourneWubbena) {
  SyntheticSession s = cleanSession();
  addSlip(s, 20, 5, 0, 77.0);  // 77 lambda1 ~= 60 lambda2: GF step 0.2 mm, MW step 17 cycles
  addSlip(s, 20, 5, 1, 60.0);
  SlipDetector d(options());
  d.run(s.store);
  EXPECT_FALSE(rec(s, 20, 5).slot[0].arcStartCause & kArcGeometryFree);
  EXPECT_TRUE(rec(s, 20, 5).slot[0].arcStartCause & kArcMw);
}

TEST(SlipDetector, CommonModeStepIsNotASlip) {
  SyntheticSession s = cleanSession();
  // An 8 cm wind-up-like step on L1 of every satellite at once: above the 5 cm GF threshold, so
  // only the per-epoch median removal keeps it from counting as a slip.
  for (std::size_t e = 8; e < s.store.size(); ++e)
    for (int i = 0; i < int(s.sats.size()); ++i) rec(s, int(e), i).slot[0].roverPhase_cyc += 0.08 / rec(s, int(e), i).wavelength_m(0);
  SlipDetector d(options());
  const auto arcs = d.run(s.store);
  EXPECT_EQ(arcs.size(), s.sats.size() * 2);
  EXPECT_EQ(d.counts().geometryFree, 0u);
}

TEST(SlipDetector, DopplerDisagreementFlagsSlip) {
  SyntheticSession s = cleanSession();
  // Doppler consistent with the phase rate (D = -dPhi/dt), then a 10-cycle slip on both carriers.
  for (std::size_t e = 1; e < s.store.size(); ++e)
    for (int i = 0; i < int(s.sats.size()); ++i)
      for (int k = 0; k < 2; ++k) {
        const double rate = rec(s, int(e), i).slot[k].roverPhase_cyc - rec(s, int(e) - 1, i).slot[k].roverPhase_cyc;
        rec(s, int(e), i).slot[k].roverDoppler_Hz = float(-rate);
        if (e == 1) rec(s, 0, i).slot[k].roverDoppler_Hz = float(-rate);
      }
  addSlip(s, 18, 0, 0, 10.0);
  addSlip(s, 18, 0, 1, 10.0);
  RtkOptions o = options();
  o.slipDoppler_cyc = 5.0;
  o.slipGeometryFree_m = 0;  // isolate the Doppler test
  o.slipMelbourneWubbena_cyc = 0;
  SlipDetector d(o);
  d.run(s.store);
  EXPECT_TRUE(rec(s, 18, 0).slot[0].arcStartCause & kArcDoppler);
  EXPECT_TRUE(rec(s, 18, 0).slot[1].arcStartCause & kArcDoppler);
  EXPECT_EQ(d.counts().doppler, 2u);
}

TEST(SlipDetector, LongGapStartsNewArcShortGapDoesNot) {
  SyntheticSession s = SyntheticSession::standard();
  s.build(40, [](int e, int i) { return !(i == 2 && e >= 10 && e < 13) && !(i == 3 && e >= 20 && e < 30); });
  RtkOptions o = options();
  o.maxOutage_epochs = 5;
  SlipDetector d(o);
  const auto arcs = d.run(s.store);
  int arcsSat2 = 0, arcsSat3 = 0;
  for (const auto& a : arcs) {
    arcsSat2 += a.sat.prn == s.sats[2].prn;
    arcsSat3 += a.sat.prn == s.sats[3].prn;
  }
  EXPECT_EQ(arcsSat2, 2);  // 3-epoch gap: same arc on both slots
  EXPECT_EQ(arcsSat3, 4);  // 10-epoch gap: new arcs
}

TEST(SlipDetector, MelbourneWubbenaOfKnownValues) {
  // Phases equal to range/lambda and codes equal to the range give MW = 0 for any range.
  const double f1 = gnss::kFreqL1_Hz, f2 = gnss::kFreqL2_Hz, r = 2.1e7;
  const double mw = melbourneWubbena_cyc(r * f1 / gnss::kSpeedOfLight_mps, r * f2 / gnss::kSpeedOfLight_mps, r, r, f1, f2);
  EXPECT_NEAR(mw, 0.0, 1e-6);
  // One cycle on L1 moves MW by exactly one widelane cycle.
  const double mw1 = melbourneWubbena_cyc(r * f1 / gnss::kSpeedOfLight_mps + 1, r * f2 / gnss::kSpeedOfLight_mps, r, r, f1, f2);
  EXPECT_NEAR(mw1 - mw, 1.0, 1e-6);
}

TEST(SlipDetector, EpochByEpochOnARollingStoreGivesTheArcsOfRun) {
  // The streaming gss-window's use: detect() per epoch on a store that forgets old epochs gives the
  // same arc ids per slot and the same arc table as run() over the whole session, and closes an arc
  // as soon as it cannot go on.
  SyntheticSession s = SyntheticSession::standard();
  s.build(120, [](int e, int i) { return !(i == 2 && e >= 10 && e < 13) && !(i == 3 && e >= 20 && e < 40); });
  rec(s, 50, 4).slot[1].lli = 1;
  addSlip(s, 70, 1, 0, 3.0);
  RtkOptions o = options();
  o.maxOutage_epochs = 5;
  SyntheticSession batch = s;
  SlipDetector d(o);
  const std::vector<ArcInfo> arcs = d.run(batch.store);
  MeasurementStore r;
  r.numFrequencies = s.store.numFrequencies;
  SlipDetector stream(o);
  stream.reset();
  std::vector<ArcInfo> streamed;
  auto arcOfSat = [&](const std::vector<ArcInfo>& as, int satIndex, int slot) {
    const ArcInfo* last = nullptr;
    for (const ArcInfo& a : as)
      if (a.sat.prn == s.sats[std::size_t(satIndex)].prn && a.slot == slot) last = &a;
    return last;
  };
  for (std::size_t e = 0; e < s.store.size(); ++e) {
    r.append(s.store.epoch(e), s.store.begin(e), s.store.end(e));
    stream.detect(e, r, streamed);
    r.dropBefore(e);  // nothing but the epoch itself is read
    for (std::size_t i = 0; i < std::size_t(r.end(e) - r.begin(e)); ++i)
      for (int f = 0; f < 2; ++f) {
        ASSERT_EQ(r.begin(e)[i].slot[f].arcId, batch.store.begin(e)[i].slot[f].arcId) << e;
        ASSERT_EQ(r.begin(e)[i].slot[f].arcStartCause, batch.store.begin(e)[i].slot[f].arcStartCause) << e;
      }
    // Satellite 3 last seen at 19: its arcs may go on until epoch 25 (a 5-epoch outage), not after.
    if (e == 24 || e == 25) {
      EXPECT_EQ(arcOfSat(streamed, 3, 0)->open, e == 24) << e;
      EXPECT_EQ(arcOfSat(streamed, 3, 1)->open, e == 24) << e;
    }
    if (e == 60) {
      EXPECT_TRUE(arcOfSat(streamed, 0, 0)->open);
    }
  }
  EXPECT_GT(r.firstEpoch(), 0u);
  stream.finish(streamed);
  ASSERT_EQ(streamed.size(), arcs.size());
  for (std::size_t k = 0; k < arcs.size(); ++k) {
    EXPECT_EQ(streamed[k].sat, arcs[k].sat);
    EXPECT_EQ(streamed[k].slot, arcs[k].slot);
    EXPECT_EQ(streamed[k].startCause, arcs[k].startCause);
    EXPECT_EQ(streamed[k].firstEpoch, arcs[k].firstEpoch);
    EXPECT_EQ(streamed[k].lastEpoch, arcs[k].lastEpoch);
    EXPECT_EQ(streamed[k].numEpochs, arcs[k].numEpochs);
    EXPECT_FALSE(streamed[k].open);
    EXPECT_FALSE(arcs[k].open);
  }
  EXPECT_EQ(stream.counts().lli, d.counts().lli);
  EXPECT_EQ(stream.counts().gap, d.counts().gap);
  EXPECT_EQ(stream.counts().geometryFree + stream.counts().melbourneWubbena,
            d.counts().geometryFree + d.counts().melbourneWubbena);
  EXPECT_GT(arcs.size(), s.sats.size() * 2 + 4);  // the gap, the LLI and the slip made new arcs
}

}  // namespace
}  // namespace gss::rtk
