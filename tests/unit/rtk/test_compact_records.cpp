// Compact session records: the measurement store's derived wavelengths and packed arc word, and
// the filter trajectory's Graph detail (what the GSSM builder reads) against the Full records.
#include <gtest/gtest.h>

#include <limits>
#include <map>

#include "gss/gnss/constants.h"
#include "gss/gnss/signal.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/rtk_processor.h"
#include "gss/rtk/slip_detector.h"
#include "synthetic_session.h"

namespace gss::rtk {
namespace {

using gnss::GnssSystem;
using test::SyntheticSession;

TEST(MeasurementStore, RecordsStayCompact) {
  // 24 h at 1 Hz with ~20 satellites is 1.7e6 records: every byte here is 1.7 MB.
  EXPECT_EQ(sizeof(SlotObservation), 40u);
  EXPECT_LE(sizeof(SatelliteRecord), 216u);
}

TEST(MeasurementStore, DerivedWavelengthsEqualTheBuildersExpression) {
  const GnssSystem systems[] = {GnssSystem::GPS, GnssSystem::Galileo, GnssSystem::BeiDou, GnssSystem::QZSS};
  for (GnssSystem sys : systems)
    for (int f = 0; f < kMaxFreqSlots; ++f) {
      SatelliteRecord r;
      r.sat = gnss::SatId(sys, 1);
      const double freq = gnss::carrierFrequency_Hz(sys, bandOfSlot(sys, f), 0);
      ASSERT_GT(freq, 0.0);
      EXPECT_EQ(r.freq_Hz(f), freq);  // bitwise: the filter's results must not move
      EXPECT_EQ(r.wavelength_m(f), gnss::kSpeedOfLight_mps / freq);
    }
  // GLONASS FDMA: every channel of the table, and one outside it (computed on the fly).
  for (int k = -7; k <= 10; ++k)
    for (int f = 0; f < 2; ++f) {
      SatelliteRecord r;
      r.sat = gnss::SatId(GnssSystem::GLONASS, 3);
      r.glonassChannel = int8_t(k);
      const double freq = gnss::carrierFrequency_Hz(GnssSystem::GLONASS, bandOfSlot(GnssSystem::GLONASS, f), k);
      EXPECT_EQ(r.freq_Hz(f), freq) << "channel " << k;
      EXPECT_EQ(r.wavelength_m(f), gnss::kSpeedOfLight_mps / freq) << "channel " << k;
    }
  EXPECT_NE(slotFrequency_Hz(GnssSystem::GLONASS, 0, -7), slotFrequency_Hz(GnssSystem::GLONASS, 0, 6));
  EXPECT_EQ(slotFrequency_Hz(GnssSystem::GPS, kMaxFreqSlots, 0), 0.0);
}

TEST(MeasurementStore, ArcWordFieldsDoNotOverlap) {
  SlotObservation o;
  EXPECT_EQ(o.arcId, 0u);
  EXPECT_EQ(o.arcStartCause, 0u);
  EXPECT_EQ(o.lli, 0u);
  o.arcId = SlotObservation::kMaxArcId;
  EXPECT_EQ(o.arcStartCause, 0u);
  EXPECT_EQ(o.lli, 0u);
  o.arcStartCause = kArcFirst | kArcGap | kArcLli | kArcGeometryFree | kArcMw | kArcDoppler;
  o.lli = 1;
  EXPECT_EQ(o.arcId, SlotObservation::kMaxArcId);
  EXPECT_EQ(o.arcStartCause, 63u);
  o.arcId = 12345;
  EXPECT_EQ(o.arcId, 12345u);
  EXPECT_EQ(o.arcStartCause, 63u);
  EXPECT_EQ(o.lli, 1u);
  EXPECT_EQ(o.roverDoppler_Hz, 0.0f);
}

/** A kinematic session with a code outlier (rejected by the 30 m gate) and a slip (new arc). */
struct Session {
  SyntheticSession s = SyntheticSession::standard();
  RtkOptions o;
  std::vector<ArcInfo> arcs;
  Session() {
    s.codeNoise_m = 0.3;
    s.phaseNoise_m = 0.002;
    s.build(50, [](int e, int i) { return !(i == 6 && e >= 30 && e < 33); });  // G28: a 3-epoch gap, then a new arc
    for (std::size_t e = 20; e < 24; ++e) s.store.sats[s.store.epochs[e].firstSat + 2].slot[0].roverCode_m += 80.0;
    o.positionModel = PositionModel::Static;
    o.arMode = ArMode::Continuous;
    o.slipDoppler_cyc = 0;
    o.maxOutage_epochs = 1;
    SlipDetector d(o);
    arcs = d.run(s.store);
  }
};

TEST(FilterTrajectory, GraphDetailKeepsWhatTheGraphReads) {
  Session ss;
  const FilterTrajectory full = runPass(ss.o, ss.s.store, ss.arcs, PassDirection::Forward, nullptr, TrajectoryDetail::Full);
  const FilterTrajectory graph = runPass(ss.o, ss.s.store, ss.arcs, PassDirection::Forward, nullptr, TrajectoryDetail::Graph);
  const FilterTrajectory summary = runPass(ss.o, ss.s.store, ss.arcs, PassDirection::Forward, nullptr, TrajectoryDetail::Summary);
  ASSERT_EQ(full.epochs.size(), graph.epochs.size());
  ASSERT_GT(ss.arcs.size(), 7u * 2);  // the gap started new arcs

  // The summaries are the same filter run.
  for (std::size_t k = 0; k < full.epochs.size(); ++k) {
    const TrajectoryEpoch &a = full.epochs[k], &b = graph.epochs[k];
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.floatPosition(), b.floatPosition());
    EXPECT_EQ(a.fixedPosition(), b.fixedPosition());
    EXPECT_EQ(a.ratio, b.ratio);
    EXPECT_EQ(summary.epochs[k].floatPosition(), a.floatPosition());
  }

  // Rejected phase/code DDs, epoch by epoch, in order; nothing else.
  std::size_t rejected = 0;
  for (std::size_t k = 0; k < full.epochs.size(); ++k) {
    std::vector<const DdRecord*> expect;
    const TrajectoryEpoch &a = full.epochs[k], &b = graph.epochs[k];
    for (uint32_t i = a.firstDd; i < a.firstDd + a.numDd; ++i)
      if (full.dds[i].rejected && !full.dds[i].doppler) expect.push_back(&full.dds[i]);
    ASSERT_EQ(b.numDd, expect.size()) << "epoch " << k;
    for (std::size_t i = 0; i < expect.size(); ++i) {
      const DdRecord& d = graph.dds[b.firstDd + i];
      EXPECT_EQ(d.sat, expect[i]->sat);
      EXPECT_EQ(d.ref, expect[i]->ref);
      EXPECT_EQ(d.slot, expect[i]->slot);
      EXPECT_EQ(d.phase, expect[i]->phase);
      EXPECT_TRUE(d.rejected);
    }
    rejected += expect.size();
    EXPECT_EQ(b.numBias, 0);
  }
  EXPECT_GE(rejected, 4u);  // the 80 m code errors
  EXPECT_EQ(graph.dds.size(), rejected);

  // Fixed DD integers: each (arc, reference arc, integer) once, at the first epoch the full run has
  // it (the graph's hypotheses), and again only when the integer of the pair changes.
  std::map<std::pair<uint32_t, uint32_t>, int32_t> last;
  std::size_t expectedFixes = 0;
  for (std::size_t k = 0; k < full.epochs.size(); ++k) {
    const TrajectoryEpoch &a = full.epochs[k], &b = graph.epochs[k];
    std::vector<const FixedAmbiguity*> expect;
    for (uint32_t i = a.firstFix; i < a.firstFix + a.numFix; ++i) {
      const FixedAmbiguity& f = full.fixes[i];
      const auto it = last.find({f.arcId, f.refArcId});
      if (it != last.end() && it->second == f.value_cyc) continue;
      last[{f.arcId, f.refArcId}] = f.value_cyc;
      expect.push_back(&f);
    }
    ASSERT_EQ(b.numFix, expect.size()) << "epoch " << k;
    for (std::size_t i = 0; i < expect.size(); ++i) {
      const FixedAmbiguity& f = graph.fixes[b.firstFix + i];
      EXPECT_EQ(f.arcId, expect[i]->arcId);
      EXPECT_EQ(f.refArcId, expect[i]->refArcId);
      EXPECT_EQ(f.value_cyc, expect[i]->value_cyc);
    }
    expectedFixes += expect.size();
  }
  EXPECT_GT(expectedFixes, 0u) << "the session fixes";
  EXPECT_LT(expectedFixes, full.fixes.size() / 4) << "one record per pair, not per epoch";
  EXPECT_EQ(graph.fixes.size(), expectedFixes);
  EXPECT_FALSE(full.fixes.empty());

  // One bias record per arc: the first of the smallest sigmas of the per-epoch records.
  std::map<uint32_t, BiasRecord> best;
  for (const BiasRecord& b : full.biases) {
    auto it = best.find(b.arcId);
    if (it == best.end() || b.std_cyc < it->second.std_cyc) best[b.arcId] = b;
  }
  ASSERT_EQ(graph.biases.size(), best.size());
  for (const BiasRecord& b : graph.biases) {
    ASSERT_TRUE(best.count(b.arcId)) << "arc " << b.arcId;
    EXPECT_EQ(b.value_cyc, best[b.arcId].value_cyc) << "arc " << b.arcId;
    EXPECT_EQ(b.std_cyc, best[b.arcId].std_cyc) << "arc " << b.arcId;
  }
  EXPECT_LT(graph.bytesUsed(), full.bytesUsed() / 4);
  EXPECT_TRUE(summary.dds.empty() && summary.biases.empty() && summary.fixes.empty());
}

TEST(FilterTrajectory, SliceKeepsEachEpochsOwnRecords) {
  Session ss;
  const FilterTrajectory full = runPass(ss.o, ss.s.store, ss.arcs, PassDirection::Forward, nullptr, TrajectoryDetail::Full);
  const std::size_t begin = 15, end = 30;  // the 80 m code errors at 20-23 are inside
  const FilterTrajectory part = full.slice(begin, end);
  ASSERT_EQ(part.epochs.size(), end - begin);
  EXPECT_EQ(part.biases.size(), full.biases.size());
  EXPECT_EQ(part.arcs.size(), full.arcs.size());
  std::size_t dds = 0, fixes = 0;
  for (std::size_t k = 0; k < part.epochs.size(); ++k) {
    const TrajectoryEpoch &a = full.epochs[begin + k], &b = part.epochs[k];
    EXPECT_EQ(b.storeEpoch, a.storeEpoch);
    EXPECT_EQ(b.floatPosition(), a.floatPosition());
    ASSERT_EQ(b.numDd, a.numDd);
    ASSERT_EQ(b.numFix, a.numFix);
    EXPECT_EQ(b.firstDd, dds);  // re-based, in order
    EXPECT_EQ(b.firstFix, fixes);
    for (uint32_t i = 0; i < a.numDd; ++i) {
      const DdRecord &x = full.dds[a.firstDd + i], &y = part.dds[b.firstDd + i];
      EXPECT_EQ(y.sat, x.sat);
      EXPECT_EQ(y.rejected, x.rejected);
      EXPECT_EQ(y.innovation_m, x.innovation_m);
    }
    for (uint32_t i = 0; i < a.numFix; ++i) EXPECT_EQ(part.fixes[b.firstFix + i].value_cyc, full.fixes[a.firstFix + i].value_cyc);
    EXPECT_EQ(b.firstBias, a.firstBias);  // bias records are kept whole
    dds += b.numDd;
    fixes += b.numFix;
  }
  EXPECT_EQ(part.dds.size(), dds);
  EXPECT_EQ(part.fixes.size(), fixes);
  EXPECT_GT(dds, 0u);
  EXPECT_TRUE(full.slice(40, 10).epochs.empty());
  EXPECT_EQ(full.slice(full.epochs.size() - 3, full.epochs.size() + 5).epochs.size(), 3u);
}

}  // namespace
}  // namespace gss::rtk
