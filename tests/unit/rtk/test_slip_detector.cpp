// Slip detectors on a synthetic session: LLI, geometry-free (single-frequency slip, same cycles on
// both frequencies), Melbourne-Wubbena (77:60 slip the geometry-free test cannot see), Doppler, and
// no false alarm on common-mode phase steps (wind-up) thanks to the median removal.
#include <gtest/gtest.h>

#include "gss/gnss/constants.h"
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

/** Rover Doppler consistent with the phase rate (D = -dPhi/dt) on every satellite and slot. */
void setConsistentDoppler(SyntheticSession& s) {
  for (std::size_t e = 1; e < s.store.size(); ++e)
    for (int i = 0; i < int(s.sats.size()); ++i)
      for (int k = 0; k < 2; ++k) {
        const double rate = rec(s, int(e), i).slot[k].roverPhase_cyc - rec(s, int(e) - 1, i).slot[k].roverPhase_cyc;
        rec(s, int(e), i).slot[k].roverDoppler_Hz = float(-rate);
        if (e == 1) rec(s, 0, i).slot[k].roverDoppler_Hz = float(-rate);
      }
}

RtkOptions options() {
  RtkOptions o;
  o.slipDoppler_cyc = 0;  // no Doppler in these sessions unless a test adds it
  return o;
}

/** The Doppler test alone, at `threshold_cyc`. */
RtkOptions dopplerTestOnly(double threshold_cyc) {
  RtkOptions o = options();
  o.slipDoppler_cyc = threshold_cyc;
  o.slipGeometryFree_m = 0;
  o.slipMelbourneWubbena_cyc = 0;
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
  setConsistentDoppler(s);
  addSlip(s, 18, 0, 0, 10.0);
  addSlip(s, 18, 0, 1, 10.0);
  SlipDetector d(dopplerTestOnly(5.0));
  d.run(s.store);
  EXPECT_TRUE(rec(s, 18, 0).slot[0].arcStartCause & kArcDoppler);
  EXPECT_TRUE(rec(s, 18, 0).slot[1].arcStartCause & kArcDoppler);
  EXPECT_EQ(d.counts().doppler, 2u);
}

TEST(SlipDetector, ReceiverClockJumpIsNoDopplerSlip) {
  SyntheticSession s = cleanSession();
  setConsistentDoppler(s);
  // A -1 ms receiver clock jump at epoch 18 (clock steering): every phase moves by c dT and the time
  // tag by dT, i.e. by dT (c / lambda + D) cycles (~ -5e6 cycles), the same in metres to a few
  // decimetres across satellites; satellite 2 also slips 3 cycles on L1 there.
  const double jump_s = -1e-3;
  for (std::size_t e = 18; e < s.store.size(); ++e)
    for (int i = 0; i < int(s.sats.size()); ++i)
      for (int k = 0; k < 2; ++k) {
        SatelliteRecord& r = rec(s, int(e), i);
        const SatelliteRecord& at18 = rec(s, 18, i);
        r.slot[k].roverPhase_cyc += jump_s * (gnss::kSpeedOfLight_mps / r.wavelength_m(k) + double(at18.slot[k].roverDoppler_Hz));
      }
  addSlip(s, 18, 2, 0, 3.0);
  SlipDetector d(dopplerTestOnly(1.0));
  d.run(s.store);
  EXPECT_EQ(d.counts().doppler, 1u);
  EXPECT_TRUE(rec(s, 18, 2).slot[0].arcStartCause & kArcDoppler);
  EXPECT_EQ(rec(s, 18, 2).slot[1].arcStartCause, 0);
  EXPECT_EQ(rec(s, 18, 0).slot[0].arcStartCause, 0);
}

/** The windowed geometry-free test alone (per-epoch GF above a 1/1 slip's 5.4 cm, no Doppler, MW
 *  blind to equal cycles anyway). */
RtkOptions windowedGeometryFreeOnly() {
  RtkOptions o = options();
  o.slipGeometryFree_m = 0.08;
  o.slipMelbourneWubbena_cyc = 0;
  return o;
}

TEST(SlipDetector, WindowedGeometryFreeFindsASameCycleSlipTheEpochTestMisses) {
  SyntheticSession s = SyntheticSession::standard();
  s.phaseNoise_m = 0.003;
  s.build(120, [](int, int) { return true; });
  addSlip(s, 60, 2, 0, 1.0);
  addSlip(s, 60, 2, 1, 1.0);  // GF -5.4 cm, MW unchanged
  SlipDetector d(windowedGeometryFreeOnly());
  const auto arcs = d.run(s.store);
  EXPECT_EQ(d.counts().geometryFree, 0u);
  EXPECT_EQ(d.counts().geometryFreeWindow, 2u);
  ASSERT_EQ(arcs.size(), s.sats.size() * 2 + 2);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(rec(s, 60, 2).slot[k].arcStartCause, kArcGeometryFreeWindow);
    EXPECT_NE(rec(s, 60, 2).slot[k].arcId, rec(s, 59, 2).slot[k].arcId);
    EXPECT_EQ(rec(s, 60, 2).slot[k].arcId, rec(s, 119, 2).slot[k].arcId);
    const ArcInfo& before = arcs[rec(s, 59, 2).slot[k].arcId - 1];
    const ArcInfo& after = arcs[rec(s, 60, 2).slot[k].arcId - 1];
    EXPECT_EQ(before.lastEpoch, 59u);
    EXPECT_EQ(before.numEpochs, 60u);
    EXPECT_EQ(after.firstEpoch, 60u);
    EXPECT_EQ(after.numEpochs, 60u);
  }
  for (std::size_t a = 1; a < arcs.size(); ++a) EXPECT_LE(arcs[a - 1].firstEpoch, arcs[a].firstEpoch);  // ids by start
  for (std::size_t e = 0; e < s.store.size(); ++e)  // every record points at an arc of its satellite-slot
    for (int i = 0; i < int(s.sats.size()); ++i)
      for (int k = 0; k < 2; ++k) {
        const ArcInfo& a = arcs[rec(s, int(e), i).slot[k].arcId - 1];
        EXPECT_EQ(a.sat, rec(s, int(e), i).sat);
        EXPECT_EQ(a.slot, k);
        EXPECT_TRUE(a.firstEpoch <= e && e <= a.lastEpoch);
      }
}

TEST(SlipDetector, WindowedGeometryFreeQuietOnNoise) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    SyntheticSession s = SyntheticSession::standard();
    s.phaseNoise_m = 0.005;
    s.build(300, [](int, int) { return true; }, seed);
    SlipDetector d(windowedGeometryFreeOnly());
    const auto arcs = d.run(s.store);
    EXPECT_EQ(d.counts().geometryFreeWindow, 0u) << "seed " << seed;
    EXPECT_EQ(arcs.size(), s.sats.size() * 2);
  }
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
