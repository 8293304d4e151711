#include "gss/rtk/slip_detector.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gss/gnss/constants.h"
#include "gss/gnss/median.h"
#include "gss/rtk/geometry_free_window.h"

namespace gss::rtk {

double melbourneWubbena_cyc(double phi1_cyc, double phi2_cyc, double p1_m, double p2_m, double f1_Hz, double f2_Hz) {
  // MW = (Phi1 - Phi2) - (f1 P1 + f2 P2) / ((f1 + f2) lambda_WL), lambda_WL = c / (f1 - f2)
  const double lambdaWl = gnss::kSpeedOfLight_mps / (f1_Hz - f2_Hz);
  return (phi1_cyc - phi2_cyc) - (f1_Hz * p1_m + f2_Hz * p2_m) / ((f1_Hz + f2_Hz) * lambdaWl);
}

double sdGeometryFree_m(const SatelliteRecord& s, int f) {
  const SlotObservation &a = s.slot[0], &b = s.slot[f];
  return (a.roverPhase_cyc * s.wavelength_m(0) - b.roverPhase_cyc * s.wavelength_m(f)) -
         (a.basePhaseResidual_m - b.basePhaseResidual_m);
}

namespace {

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
    const double median = steps_.size() >= 3 ? gnss::medianInPlace(steps_) : 0.0;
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
  counts_.geometryFreeWindow += GeometryFreeWindowTest(opt_.slipGfWindow_epochs, opt_.slipGfWindowStep_m).run(store, arcs);
  return arcs;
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
    clockJump_s = gnss::medianInPlace(steps_);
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
