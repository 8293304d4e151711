#pragma once
/** @file slip_detector.h
 *  Cycle-slip detection and ambiguity-arc bookkeeping over a prepared session. Runs once, before
 *  the filters, so the forward and the backward pass see the same arcs (a slip between epochs k-1
 *  and k is a property of the data, not of the direction). Tests, per satellite and slot:
 *   - first observation, or an outage longer than maxOutage_epochs;
 *   - the loss-of-lock indicator of rover or base (bit 0);
 *   - rover phase step vs integrated Doppler: |dPhi + (D_k + D_k-1)/2 dt - common| > thr * max(1, dt),
 *     `common` = dT (c + lambda D) for a receiver clock jump dT >= 1 us (the median over the
 *     epoch's satellites, >= 3: a ms clock jump moves every phase by c dT and the time tag by dT);
 *   - the single-difference geometry-free phase lambda_1 Phi_1 - lambda_f Phi_f: its step minus
 *     the median step of all satellites of the epoch (removes common-mode phase wind-up and clock
 *     effects) above thr flags both slots;
 *   - the single-difference Melbourne-Wubbena combination (widelane cycles) against its running arc
 *     mean flags both slots (catches slips the geometry-free test cannot see, ratio 77:60 on L1/L2);
 *   - run() only, after the causal tests: the windowed geometry-free test (GeometryFreeWindowTest,
 *     slipGfWindow_epochs, slipGfWindowStep_m). It needs the epochs after the slip, so the stream
 *     (detect) does not have it. NLOS excess path is the same on every carrier: GF does not see it.
 *  Every arc gets an id (1, 2, ...) stored in SlotObservation::arcId. Every test is causal (epoch k
 *  and the slot's past), so the same per-epoch step (detect) serves the whole session (run) and a
 *  stream (the streaming `gss-window`), where an arc's end is known once it cannot go on: a new arc
 *  of its satellite-slot, more than maxOutage_epochs epochs without it, or the session's end (finish). */
#include <cstdint>
#include <vector>

#include "gss/gnss/satellite.h"
#include "gss/gnss/time.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/rtk_options.h"

namespace gss::rtk {

/** One ambiguity arc: a satellite-slot with continuous phase over [firstEpoch, lastEpoch]. */
struct ArcInfo {
  gnss::SatId sat;
  uint8_t slot = 0;
  uint8_t startCause = 0;  ///< SlipCause bits
  uint32_t firstEpoch = 0, lastEpoch = 0;
  uint32_t numEpochs = 0;  ///< epochs with phase inside the arc
  /** Streaming only: the arc may still go on (lastEpoch and numEpochs are so far). An arc of
   *  SlipDetector::run, or one built by hand, has ended. */
  bool open = false;
};

struct SlipCounts {
  std::size_t lli = 0, gap = 0, geometryFree = 0, melbourneWubbena = 0, doppler = 0, geometryFreeWindow = 0;
};

class SlipDetector {
 public:
  explicit SlipDetector(const RtkOptions& opt) : opt_(opt) {}
  /** Sets arcStartCause and arcId of every slot with phase in `store`; returns the arcs (index = id - 1). */
  std::vector<ArcInfo> run(MeasurementStore& store);
  const SlipCounts& counts() const { return counts_; }

  /** Forgets every slot's history (a new session). */
  void reset();
  /** Epoch `e` (after every earlier one, since reset): sets arcStartCause and arcId of its slots
   *  with phase, appends the arcs it starts to `arcs` (index = id - 1, open) and updates the rest;
   *  arcs that can no longer go on are closed. Reads only epoch `e` of the store. */
  void detect(std::size_t e, MeasurementStore& store, std::vector<ArcInfo>& arcs);
  /** The session has ended: closes every open arc. */
  void finish(std::vector<ArcInfo>& arcs);

 private:
  struct SlotTrack {
    int64_t lastEpoch = -1;
    gnss::GpsTime lastTime;  ///< of lastEpoch (the Doppler test's dt without reading the store back)
    double lastPhase_cyc = 0;
    float lastDoppler_Hz = 0;
    uint32_t arcId = 0;
  };
  struct PairTrack {  // geometry-free and MW of slot 0 with slot f
    int64_t lastEpoch = -1;
    double lastGf_m = 0;
    double mwMean_cyc = 0;
    int mwCount = 0;
  };
  void testSlot(std::size_t e, const SatelliteRecord& s, int f, uint8_t& cause);
  void testPairs(std::size_t e, MeasurementStore& store, std::vector<uint8_t>& causes);

  RtkOptions opt_;
  std::vector<SlotTrack> slots_;  // by denseIndex * kMaxFreqSlots + slot
  std::vector<PairTrack> pairs_;
  std::vector<double> steps_;
  /** Rover phase step minus integrated Doppler [m] per record and slot of the epoch (kNoDopplerStep: not tested). */
  std::vector<double> dopplerSteps_m_;
  static constexpr double kNoDopplerStep = 1e300;
  /** Smallest receiver clock jump the Doppler test models [s] (c x 1 us = 300 m; ms steering: 300 km). */
  static constexpr double kMinClockJump_s = 1e-6;
  std::vector<uint8_t> causes_;     // per record and slot of the epoch
  std::vector<uint32_t> openArcs_;  // ids of the open arcs (at most one per satellite-slot)
  SlipCounts counts_;
};

/** Single-difference geometry-free phase [m] of slot 0 and slot f of a record (the base residuals
 *  carry the same geometry for both carriers, so it cancels). */
double sdGeometryFree_m(const SatelliteRecord& s, int f);

/** Widelane-cycle Melbourne-Wubbena value from phases [cycles] and codes [m] of two carriers. */
double melbourneWubbena_cyc(double phi1_cyc, double phi2_cyc, double p1_m, double p2_m, double f1_Hz, double f2_Hz);

}  // namespace gss::rtk
