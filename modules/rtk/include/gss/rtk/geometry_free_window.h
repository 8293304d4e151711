#pragma once
/** @file geometry_free_window.h
 *  The session's windowed geometry-free slip test (SlipDetector::run, after the causal tests). Per
 *  satellite slot pair (0, f) and per segment of it inside one arc of each slot, the step
 *  S_k = mean(GF_k .. GF_k+W-1) - mean(GF_k-W .. GF_k-1) of the single-difference geometry-free
 *  phase, minus the epoch's median step over the satellites (>= 3), splits both slots at epoch k
 *  when |S_k| is the peak of its +-W neighbourhood and above
 *    - minStep_m,
 *    - 4 sigmas of S from the scatter inside both windows, and
 *    - 6 robust spreads (1.4826 MAD) of |S| over kContextWindows windows beyond the peak's
 *      triangle on each side, the larger side counting (canyon phase multipath moves GF by
 *      centimetres over seconds, which the scatter inside the windows does not show).
 *  A 1-cycle slip on L1 and L2 moves GF by 5.4 cm, at the per-epoch test's 5 cm; the window's mean
 *  brings the noise down by sqrt(W / 2). It needs the epochs after the slip, so the stream
 *  (SlipDetector::detect) does not have it. */
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gss/rtk/measurement_store.h"
#include "gss/rtk/slip_detector.h"

namespace gss::rtk {

class GeometryFreeWindowTest {
 public:
  /** W = window_epochs samples on each side; off (run() does nothing) for W < 2 or minStep_m <= 0. */
  GeometryFreeWindowTest(int window_epochs, double minStep_m) : W_(window_epochs), minStep_m_(minStep_m) {}
  /** Splits the arcs of `store` (ids in SlotObservation::arcId, `arcs` indexed by id - 1) where the
   *  test flags, with start cause kArcGeometryFreeWindow, and numbers all arcs by first epoch again
   *  as the causal pass does. Returns the number of slots split. */
  std::size_t run(MeasurementStore& store, std::vector<ArcInfo>& arcs);

 private:
  /** One SD geometry-free sample of a satellite's slot pair (0, f). */
  struct Sample {
    uint32_t series;  ///< denseIndex * kMaxFreqSlots + f
    uint32_t epoch;
    uint32_t rec;  ///< index into store.sats
    double gf_m;
  };
  static constexpr float kNoStep = 1e30f;
  static constexpr double kSigmas = 4.0, kContextSpreads = 6.0;
  static constexpr std::size_t kContextWindows = 3;

  /** samples_ in epoch order: every record with phase in an arc on slot 0 and slot f. */
  void collectSamples(const MeasurementStore& store);
  /** order_: sample indices by series, in epoch order (a stable counting sort). */
  void orderBySeries();
  /** fn(lo, hi) for each range [lo, hi) of order_ in one series and one arc of each slot. */
  template <class Fn>
  void forEachSegment(const MeasurementStore& store, Fn&& fn) const;
  /** step_ and sigma_ per sample (kNoStep within W of a segment's ends). */
  void windowSteps(const MeasurementStore& store);
  /** Subtracts each epoch's median step per slot pair (>= 3 satellites). */
  void removeEpochMedians();
  /** Whether order_[i] is a peak of |S| within its +-W neighbourhood in segment [lo, hi). */
  bool isPeak(std::size_t lo, std::size_t hi, std::size_t i) const;
  /** The larger robust spread of |S| over the context on either side of order_[i]; < 0 when either
   *  side holds fewer than W steps (too little of the arc to tell). */
  double contextSpread(std::size_t lo, std::size_t hi, std::size_t i);
  /** Sample indices where the test flags. */
  std::vector<uint32_t> findSplits(const MeasurementStore& store);
  /** Starts a new arc of slot f of sample x's satellite at its epoch (unless one starts there). */
  std::size_t splitSlot(MeasurementStore& store, std::vector<ArcInfo>& arcs, const Sample& x, int f) const;
  static void numberByStart(MeasurementStore& store, std::vector<ArcInfo>& arcs);

  int W_;
  double minStep_m_;
  std::vector<Sample> samples_;
  std::vector<uint32_t> order_;
  std::vector<float> step_, sigma_, context_;
  std::vector<double> prefix1_, prefix2_, median_;
};

}  // namespace gss::rtk
