#include "gss/rtk/slip_detector.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "gss/gnss/constants.h"

namespace gss::rtk {

double melbourneWubbena_cyc(double phi1_cyc, double phi2_cyc, double p1_m, double p2_m, double f1_Hz, double f2_Hz) {
  // MW = (Phi1 - Phi2) - (f1 P1 + f2 P2) / ((f1 + f2) lambda_WL), lambda_WL = c / (f1 - f2)
  const double lambdaWl = gnss::kSpeedOfLight_mps / (f1_Hz - f2_Hz);
  return (phi1_cyc - phi2_cyc) - (f1_Hz * p1_m + f2_Hz * p2_m) / ((f1_Hz + f2_Hz) * lambdaWl);
}

namespace {

/** Single-difference geometry-free phase [m] of slot 0 and slot f (the base residuals carry the
 *  same geometry for both carriers, so it cancels). */
double sdGeometryFree_m(const SatelliteRecord& s, int f) {
  const SlotObservation &a = s.slot[0], &b = s.slot[f];
  return (a.roverPhase_cyc * s.wavelength_m(0) - b.roverPhase_cyc * s.wavelength_m(f)) -
         (a.basePhaseResidual_m - b.basePhaseResidual_m);
}

/** Single-difference MW [widelane cycles]; the base's residuals stand in for its observables (MW
 *  cancels geometry and ionosphere, so the model subtracted from them cancels too). */
double sdMelbourneWubbena_cyc(const SatelliteRecord& s, int f) {
  const SlotObservation &a = s.slot[0], &b = s.slot[f];
  const double rover = melbourneWubbena_cyc(a.roverPhase_cyc, b.roverPhase_cyc, a.roverCode_m, b.roverCode_m,
                                            s.freq_Hz(0), s.freq_Hz(f));
  const double base = melbourneWubbena_cyc(a.basePhaseResidual_m / s.wavelength_m(0),
                                           b.basePhaseResidual_m / s.wavelength_m(f), a.baseCodeResidual_m,
                                           b.baseCodeResidual_m, s.freq_Hz(0), s.freq_Hz(f));
  return rover - base;
}

/** d(phase step misfit) / d(receiver clock jump) [m/s]: c + lambda D (see SlipDetector::detect). */
double clockJumpGain_m(const SatelliteRecord& s, int f) {
  return gnss::kSpeedOfLight_mps + s.wavelength_m(f) * double(s.slot[f].roverDoppler_Hz);
}

bool usablePair(const SatelliteRecord& s, int f) {
  return s.slot[0].hasPhase() && s.slot[f].hasPhase() && s.slot[0].hasCode() && s.slot[f].hasCode() &&
         s.freq_Hz(0) != s.freq_Hz(f);
}

}  // namespace

void SlipDetector::testSlot(std::size_t e, const SatelliteRecord& s, int f, uint8_t& cause) {
  const SlotObservation& o = s.slot[f];
  SlotTrack& t = slots_[std::size_t(s.sat.denseIndex()) * kMaxFreqSlots + std::size_t(f)];
  if (t.lastEpoch < 0) {
    cause |= kArcFirst;
    return;
  }
  if (int64_t(e) - t.lastEpoch - 1 > opt_.maxOutage_epochs) {
    cause |= kArcGap;
    ++counts_.gap;
    return;
  }
  if (o.lli) {
    cause |= kArcLli;
    ++counts_.lli;
  }
}

void SlipDetector::testPairs(std::size_t e, MeasurementStore& store, std::vector<uint8_t>& causes) {
  const EpochRecord& ep = store.epoch(e);
  for (int f = 1; f < store.numFrequencies && f < kMaxFreqSlots; ++f) {
    // Geometry-free steps of this epoch, for the common-mode median.
    steps_.clear();
    for (uint32_t i = 0; i < ep.numSats; ++i) {
      const SatelliteRecord& s = store.sats[ep.firstSat + i];
      const PairTrack& p = pairs_[std::size_t(s.sat.denseIndex()) * kMaxFreqSlots + std::size_t(f)];
      if (usablePair(s, f) && p.lastEpoch >= 0 && int64_t(e) - p.lastEpoch - 1 <= opt_.maxOutage_epochs)
        steps_.push_back(sdGeometryFree_m(s, f) - p.lastGf_m);
    }
    double median = 0;
    if (steps_.size() >= 3) {
      std::nth_element(steps_.begin(), steps_.begin() + long(steps_.size() / 2), steps_.end());
      median = steps_[steps_.size() / 2];
    }
    for (uint32_t i = 0; i < ep.numSats; ++i) {
      const SatelliteRecord& s = store.sats[ep.firstSat + i];
      PairTrack& p = pairs_[std::size_t(s.sat.denseIndex()) * kMaxFreqSlots + std::size_t(f)];
      if (!usablePair(s, f)) continue;
      uint8_t& c0 = causes[std::size_t(i) * kMaxFreqSlots];
      uint8_t& cf = causes[std::size_t(i) * kMaxFreqSlots + std::size_t(f)];
      const double gf = sdGeometryFree_m(s, f), mw = sdMelbourneWubbena_cyc(s, f);
      const bool continuous = p.lastEpoch >= 0 && int64_t(e) - p.lastEpoch - 1 <= opt_.maxOutage_epochs;
      uint8_t found = 0;
      if (continuous && opt_.slipGeometryFree_m > 0 && std::fabs(gf - p.lastGf_m - median) > opt_.slipGeometryFree_m) {
        found |= kArcGeometryFree;
        ++counts_.geometryFree;
      }
      if (continuous && p.mwCount >= 2 && opt_.slipMelbourneWubbena_cyc > 0 &&
          std::fabs(mw - p.mwMean_cyc) > opt_.slipMelbourneWubbena_cyc) {
        found |= kArcMw;
        ++counts_.melbourneWubbena;
      }
      c0 |= found;
      cf |= found;
      if (c0 || cf) p.mwCount = 0;  // a new arc of either slot restarts the MW average
      p.lastEpoch = int64_t(e);
      p.lastGf_m = gf;
      ++p.mwCount;
      p.mwMean_cyc += (mw - p.mwMean_cyc) / p.mwCount;
    }
  }
}

std::vector<ArcInfo> SlipDetector::run(MeasurementStore& store) {
  reset();
  std::vector<ArcInfo> arcs;
  for (std::size_t e = store.firstEpoch(); e < store.size(); ++e) detect(e, store, arcs);
  finish(arcs);
  splitAtGeometryFreeSteps(store, arcs);
  return arcs;
}

namespace {

/** One SD geometry-free sample of a satellite's slot pair (0, f), for the windowed test. */
struct GfSample {
  uint32_t series;  ///< denseIndex * kMaxFreqSlots + f
  uint32_t epoch;
  uint32_t rec;     ///< index into store.sats
  double gf_m;
};

/** The record of `sat` in epoch `e`, or nullptr. */
SatelliteRecord* findSat(MeasurementStore& store, std::size_t e, gnss::SatId sat) {
  const EpochRecord& ep = store.epoch(e);
  for (uint32_t i = 0; i < ep.numSats; ++i)
    if (store.sats[ep.firstSat + i].sat == sat) return &store.sats[ep.firstSat + i];
  return nullptr;
}

}  // namespace

void SlipDetector::splitAtGeometryFreeSteps(MeasurementStore& store, std::vector<ArcInfo>& arcs) {
  const int W = opt_.slipGfWindow_epochs;
  if (W < 2 || opt_.slipGfWindowStep_m <= 0 || store.numFrequencies < 2) return;
  constexpr float kNoStep = 1e30f;
  constexpr double kSigmas = 4.0, kContextSpreads = 6.0;
  // Samples in epoch order, with phase on both slots of the pair (in arcs).
  std::vector<GfSample> samples;
  for (std::size_t e = store.firstEpoch(); e < store.size(); ++e) {
    const EpochRecord& ep = store.epoch(e);
    for (uint32_t i = 0; i < ep.numSats; ++i) {
      const SatelliteRecord& s = store.sats[ep.firstSat + i];
      for (int f = 1; f < store.numFrequencies && f < kMaxFreqSlots; ++f)
        if (s.slot[0].hasPhase() && s.slot[f].hasPhase() && s.slot[0].arcId && s.slot[f].arcId && s.freq_Hz(0) != s.freq_Hz(f))
          samples.push_back({uint32_t(s.sat.denseIndex()) * kMaxFreqSlots + uint32_t(f), uint32_t(e),
                             uint32_t(ep.firstSat + i), sdGeometryFree_m(s, f)});
    }
  }
  // By series, in epoch order (a stable counting sort).
  std::vector<uint32_t> start(std::size_t(gnss::kMaxSatIndex) * kMaxFreqSlots + 1, 0), order(samples.size());
  for (const GfSample& x : samples) ++start[x.series + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  {
    std::vector<uint32_t> next(start.begin(), start.end() - 1);
    for (uint32_t k = 0; k < samples.size(); ++k) order[next[samples[k].series]++] = k;
  }
  // A segment: consecutive samples of one series within one arc of each slot.
  auto sameArcs = [&](uint32_t a, uint32_t b) {
    const SatelliteRecord &ra = store.sats[samples[a].rec], &rb = store.sats[samples[b].rec];
    const int f = int(samples[a].series % kMaxFreqSlots);
    return samples[a].series == samples[b].series && ra.slot[0].arcId == rb.slot[0].arcId && ra.slot[f].arcId == rb.slot[f].arcId;
  };
  auto forEachSegment = [&](auto&& fn) {
    for (std::size_t lo = 0; lo < order.size();) {
      std::size_t hi = lo + 1;
      while (hi < order.size() && sameArcs(order[lo], order[hi])) ++hi;
      fn(lo, hi);
      lo = hi;
    }
  };
  // Window steps S = mean(after) - mean(before) and their sigmas from the scatter inside both
  // windows (prefix sums of gf relative to the segment's first sample: gf carries the ambiguities).
  std::vector<float> step(samples.size(), kNoStep), sigma(samples.size(), 0.0f);
  std::vector<double> s1, s2;
  forEachSegment([&](std::size_t lo, std::size_t hi) {
    const std::size_t n = hi - lo;
    if (n < std::size_t(2 * W)) return;
    s1.assign(n + 1, 0.0);
    s2.assign(n + 1, 0.0);
    const double g0 = samples[order[lo]].gf_m;
    for (std::size_t i = 0; i < n; ++i) {
      const double g = samples[order[lo + i]].gf_m - g0;
      s1[i + 1] = s1[i] + g;
      s2[i + 1] = s2[i] + g * g;
    }
    for (std::size_t i = std::size_t(W); i + std::size_t(W) <= n; ++i) {
      const double mb = (s1[i] - s1[i - W]) / W, ma = (s1[i + W] - s1[i]) / W;
      const double ss = (s2[i] - s2[i - W]) - W * mb * mb + (s2[i + W] - s2[i]) - W * ma * ma;
      step[order[lo + i]] = float(ma - mb);
      sigma[order[lo + i]] = float(std::sqrt(std::max(0.0, ss) / (2 * W - 2) * 2.0 / W));
    }
  });
  // Minus the epoch's median step per pair (>= 3 satellites), as the per-epoch test.
  for (std::size_t lo = 0; lo < samples.size();) {
    std::size_t hi = lo;
    while (hi < samples.size() && samples[hi].epoch == samples[lo].epoch) ++hi;
    for (int f = 1; f < kMaxFreqSlots; ++f) {
      steps_.clear();
      for (std::size_t k = lo; k < hi; ++k)
        if (int(samples[k].series % kMaxFreqSlots) == f && step[k] != kNoStep) steps_.push_back(step[k]);
      if (steps_.size() < 3) continue;
      std::nth_element(steps_.begin(), steps_.begin() + long(steps_.size() / 2), steps_.end());
      const double median = steps_[steps_.size() / 2];
      for (std::size_t k = lo; k < hi; ++k)
        if (int(samples[k].series % kMaxFreqSlots) == f && step[k] != kNoStep) step[k] = float(step[k] - median);
    }
    lo = hi;
  }
  // A slip at the peak of |S| (S is a triangle of half-width W around it), in time order. The
  // scatter inside the windows misses errors correlated over seconds (canyon phase multipath moves
  // GF by centimetres over a window): S must also stand out of its own context, the robust spread
  // of S over the kContext windows on each side beyond the triangle.
  constexpr std::size_t kContext = 3;
  std::vector<float> context;
  std::vector<uint32_t> splitAt;  // sample indices
  forEachSegment([&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      const float si = step[order[i]];
      if (si == kNoStep || std::fabs(si) <= std::max(opt_.slipGfWindowStep_m, kSigmas * sigma[order[i]])) continue;
      bool peak = true;
      for (std::size_t j = i > lo + W ? i - W + 1 : lo; j < std::min(hi, i + W) && peak; ++j) {
        const float sj = step[order[j]];
        if (j != i && sj != kNoStep && (j < i ? std::fabs(sj) >= std::fabs(si) : std::fabs(sj) > std::fabs(si))) peak = false;
      }
      if (!peak) continue;
      // Each side on its own (the larger spread counts): a canyon's onset is a quiet arc before,
      // a noisy one after.
      const std::size_t reach = (kContext + 1) * std::size_t(W);
      double spread = 0;
      bool known = true;
      for (int side = 0; side < 2 && known; ++side) {
        context.clear();
        const std::size_t from = side == 0 ? (i > lo + reach ? i - reach : lo) : i + W;
        const std::size_t to = side == 0 ? (i + 1 > lo + W ? i + 1 - W : lo) : std::min(hi, i + reach);
        for (std::size_t j = from; j < to; ++j)
          if (step[order[j]] != kNoStep) context.push_back(std::fabs(step[order[j]]));
        known = context.size() >= std::size_t(W);  // too little of the arc around it to tell
        if (!known) break;
        std::nth_element(context.begin(), context.begin() + long(context.size() / 2), context.end());
        spread = std::max(spread, 1.4826 * context[context.size() / 2]);
      }
      if (known && std::fabs(si) > kContextSpreads * spread) splitAt.push_back(order[i]);
    }
  });
  if (splitAt.empty()) return;
  // Both slots start a new arc at the sample's epoch (unless one starts there already).
  for (uint32_t k : splitAt) {
    const GfSample& x = samples[k];
    const int pair[2] = {0, int(x.series % kMaxFreqSlots)};
    for (int f : pair) {
      SatelliteRecord& r = store.sats[x.rec];
      if (r.slot[f].arcStartCause) continue;
      const uint32_t old = r.slot[f].arcId;
      ArcInfo& a = arcs[old - 1];
      ArcInfo fresh = a;
      fresh.startCause = kArcGeometryFreeWindow;
      fresh.firstEpoch = x.epoch;
      fresh.numEpochs = 0;
      arcs.push_back(fresh);
      const uint32_t id = uint32_t(arcs.size());
      uint32_t lastBefore = a.firstEpoch;
      for (std::size_t e = a.firstEpoch; e < x.epoch; ++e)
        if (const SatelliteRecord* p = findSat(store, e, r.sat); p && p->slot[f].arcId == old) lastBefore = uint32_t(e);
      for (std::size_t e = x.epoch; e <= arcs[old - 1].lastEpoch; ++e)
        if (SatelliteRecord* p = findSat(store, e, r.sat); p && p->slot[f].arcId == old) {
          p->slot[f].arcId = id;
          ++arcs.back().numEpochs;
        }
      r.slot[f].arcStartCause = kArcGeometryFreeWindow;
      arcs[old - 1].lastEpoch = lastBefore;
      arcs[old - 1].numEpochs -= arcs.back().numEpochs;
      ++counts_.geometryFreeWindow;
    }
  }
  // Ids in order of first epoch again, as the causal pass numbers them.
  std::vector<uint32_t> byStart(arcs.size());
  std::iota(byStart.begin(), byStart.end(), 0u);
  std::stable_sort(byStart.begin(), byStart.end(), [&](uint32_t a, uint32_t b) { return arcs[a].firstEpoch < arcs[b].firstEpoch; });
  std::vector<uint32_t> newId(arcs.size() + 1, 0);
  std::vector<ArcInfo> sorted(arcs.size());
  for (uint32_t k = 0; k < byStart.size(); ++k) {
    newId[byStart[k] + 1] = k + 1;
    sorted[k] = arcs[byStart[k]];
  }
  arcs.swap(sorted);
  for (SatelliteRecord& r : store.sats)
    for (SlotObservation& o : r.slot)
      if (o.arcId) o.arcId = newId[o.arcId];
}

void SlipDetector::reset() {
  slots_.assign(std::size_t(gnss::kMaxSatIndex) * kMaxFreqSlots, SlotTrack{});
  pairs_.assign(std::size_t(gnss::kMaxSatIndex) * kMaxFreqSlots, PairTrack{});
  openArcs_.clear();
  counts_ = {};
}

void SlipDetector::detect(std::size_t e, MeasurementStore& store, std::vector<ArcInfo>& arcs) {
  if (slots_.empty()) reset();
  const EpochRecord& ep = store.epoch(e);
  causes_.assign(std::size_t(ep.numSats) * kMaxFreqSlots, 0);
  dopplerSteps_m_.assign(std::size_t(ep.numSats) * kMaxFreqSlots, kNoDopplerStep);
  steps_.clear();  // one Doppler step per satellite, for the common-mode median
  for (uint32_t i = 0; i < ep.numSats; ++i) {
    const SatelliteRecord& s = store.sats[ep.firstSat + i];
    bool counted = false;
    for (int f = 0; f < store.numFrequencies && f < kMaxFreqSlots; ++f) {
      if (!s.slot[f].hasPhase()) continue;
      const std::size_t k = std::size_t(i) * kMaxFreqSlots + std::size_t(f);
      testSlot(e, s, f, causes_[k]);
      const SlotTrack& t = slots_[std::size_t(s.sat.denseIndex()) * kMaxFreqSlots + std::size_t(f)];
      const SlotObservation& o = s.slot[f];
      if (causes_[k] || opt_.slipDoppler_cyc <= 0 || o.roverDoppler_Hz == 0 || t.lastDoppler_Hz == 0) continue;
      // RINEX: the Doppler is positive when the range shrinks, i.e. dPhi/dt = -D.
      const double dt = ep.time - t.lastTime;
      const double predicted = -0.5 * (double(o.roverDoppler_Hz) + double(t.lastDoppler_Hz)) * dt;
      dopplerSteps_m_[k] = (o.roverPhase_cyc - t.lastPhase_cyc - predicted) * s.wavelength_m(f);
      if (!counted) steps_.push_back(dopplerSteps_m_[k] / clockJumpGain_m(s, f));
      counted = true;
    }
  }
  // A receiver clock jump dT (millisecond steering) is no slip: it moves every phase by c dT and
  // shifts the epoch's time tag by dT, so the range term by -lambda D dT: the misfit is
  // dT (c + lambda D), dT the median over >= 3 satellites (as the geometry-free test's median).
  // Below kMinClockJump_s (300 m) the median is taken as noise or slips, not a jump: a canyon epoch
  // with 3 satellites, 2 of them slipping, must not clear them (and data without jumps is tested
  // exactly as without this model).
  double clockJump_s = 0;
  if (steps_.size() >= 3) {
    std::nth_element(steps_.begin(), steps_.begin() + long(steps_.size() / 2), steps_.end());
    clockJump_s = steps_[steps_.size() / 2];
    if (std::fabs(clockJump_s) < kMinClockJump_s) clockJump_s = 0;
  }
  for (uint32_t i = 0; i < ep.numSats; ++i) {
    const SatelliteRecord& s = store.sats[ep.firstSat + i];
    for (int f = 0; f < store.numFrequencies && f < kMaxFreqSlots; ++f) {
      const std::size_t k = std::size_t(i) * kMaxFreqSlots + std::size_t(f);
      if (dopplerSteps_m_[k] == kNoDopplerStep) continue;
      const SlotTrack& t = slots_[std::size_t(s.sat.denseIndex()) * kMaxFreqSlots + std::size_t(f)];
      const double dt = ep.time - t.lastTime;
      const double misfit_m = dopplerSteps_m_[k] - clockJump_s * clockJumpGain_m(s, f);
      if (std::fabs(misfit_m) / s.wavelength_m(f) > opt_.slipDoppler_cyc * std::max(1.0, std::fabs(dt))) {
        causes_[k] |= kArcDoppler;
        ++counts_.doppler;
      }
    }
  }
  testPairs(e, store, causes_);
  for (uint32_t i = 0; i < ep.numSats; ++i) {
    SatelliteRecord& s = store.sats[ep.firstSat + i];
    for (int f = 0; f < store.numFrequencies && f < kMaxFreqSlots; ++f) {
      SlotObservation& o = s.slot[f];
      if (!o.hasPhase()) continue;
      SlotTrack& t = slots_[std::size_t(s.sat.denseIndex()) * kMaxFreqSlots + std::size_t(f)];
      const uint8_t c = causes_[std::size_t(i) * kMaxFreqSlots + std::size_t(f)];
      if (c || t.arcId == 0) {
        if (t.arcId != 0) arcs[t.arcId - 1].open = false;  // its satellite-slot starts anew
        ArcInfo a;
        a.sat = s.sat;
        a.slot = uint8_t(f);
        a.startCause = c ? c : uint8_t(kArcFirst);
        a.firstEpoch = uint32_t(e);
        a.open = true;
        arcs.push_back(a);
        if (arcs.size() > SlotObservation::kMaxArcId)
          throw std::length_error("SlipDetector: more than 2^24 - 1 ambiguity arcs in one session");
        t.arcId = uint32_t(arcs.size());
        openArcs_.push_back(t.arcId);
      }
      o.arcStartCause = c;
      o.arcId = t.arcId;
      ArcInfo& a = arcs[t.arcId - 1];
      a.lastEpoch = uint32_t(e);
      ++a.numEpochs;
      t.lastEpoch = int64_t(e);
      t.lastTime = ep.time;
      t.lastPhase_cyc = o.roverPhase_cyc;
      t.lastDoppler_Hz = o.roverDoppler_Hz;
    }
  }
  // An arc not seen for more than maxOutage_epochs cannot go on (its next epoch starts a gap arc).
  openArcs_.erase(std::remove_if(openArcs_.begin(), openArcs_.end(),
                                 [&](uint32_t id) {
                                   ArcInfo& a = arcs[id - 1];
                                   if (a.open && int64_t(e) - int64_t(a.lastEpoch) > opt_.maxOutage_epochs) a.open = false;
                                   return !a.open;
                                 }),
                  openArcs_.end());
}

void SlipDetector::finish(std::vector<ArcInfo>& arcs) {
  for (uint32_t id : openArcs_) arcs[id - 1].open = false;
  openArcs_.clear();
}

}  // namespace gss::rtk
