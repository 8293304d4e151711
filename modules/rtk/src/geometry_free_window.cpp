#include "gss/rtk/geometry_free_window.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "gss/gnss/median.h"

namespace gss::rtk {

std::size_t GeometryFreeWindowTest::run(MeasurementStore& store, std::vector<ArcInfo>& arcs) {
  if (W_ < 2 || minStep_m_ <= 0 || store.numFrequencies < 2) return 0;
  collectSamples(store);
  orderBySeries();
  windowSteps(store);
  removeEpochMedians();
  const std::vector<uint32_t> splitAt = findSplits(store);
  if (splitAt.empty()) return 0;
  std::size_t splits = 0;
  for (uint32_t k : splitAt)
    for (int f : {0, int(samples_[k].series % kMaxFreqSlots)}) splits += splitSlot(store, arcs, samples_[k], f);
  numberByStart(store, arcs);
  return splits;
}

void GeometryFreeWindowTest::collectSamples(const MeasurementStore& store) {
  samples_.clear();
  for (std::size_t e = store.firstEpoch(); e < store.size(); ++e) {
    const EpochRecord& ep = store.epoch(e);
    for (uint32_t i = 0; i < ep.numSats; ++i) {
      const SatelliteRecord& s = store.sats[ep.firstSat + i];
      for (int f = 1; f < store.numFrequencies && f < kMaxFreqSlots; ++f)
        if (s.slot[0].hasPhase() && s.slot[f].hasPhase() && s.slot[0].arcId && s.slot[f].arcId && s.freq_Hz(0) != s.freq_Hz(f))
          samples_.push_back({uint32_t(s.sat.denseIndex()) * kMaxFreqSlots + uint32_t(f), uint32_t(e),
                              uint32_t(ep.firstSat + i), sdGeometryFree_m(s, f)});
    }
  }
}

void GeometryFreeWindowTest::orderBySeries() {
  std::vector<uint32_t> start(std::size_t(gnss::kMaxSatIndex) * kMaxFreqSlots + 1, 0);
  for (const Sample& x : samples_) ++start[x.series + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  order_.resize(samples_.size());
  for (uint32_t k = 0; k < samples_.size(); ++k) order_[start[samples_[k].series]++] = k;
}

template <class Fn>
void GeometryFreeWindowTest::forEachSegment(const MeasurementStore& store, Fn&& fn) const {
  auto sameArcs = [&](uint32_t a, uint32_t b) {
    const SatelliteRecord &ra = store.sats[samples_[a].rec], &rb = store.sats[samples_[b].rec];
    const int f = int(samples_[a].series % kMaxFreqSlots);
    return samples_[a].series == samples_[b].series && ra.slot[0].arcId == rb.slot[0].arcId && ra.slot[f].arcId == rb.slot[f].arcId;
  };
  for (std::size_t lo = 0; lo < order_.size();) {
    std::size_t hi = lo + 1;
    while (hi < order_.size() && sameArcs(order_[lo], order_[hi])) ++hi;
    fn(lo, hi);
    lo = hi;
  }
}

void GeometryFreeWindowTest::windowSteps(const MeasurementStore& store) {
  // S = mean(after) - mean(before) and its sigma from the scatter inside both windows, by prefix
  // sums of gf relative to the segment's first sample (gf carries the ambiguities).
  step_.assign(samples_.size(), kNoStep);
  sigma_.assign(samples_.size(), 0.0f);
  const std::size_t W = std::size_t(W_);
  forEachSegment(store, [&](std::size_t lo, std::size_t hi) {
    const std::size_t n = hi - lo;
    if (n < 2 * W) return;
    prefix1_.assign(n + 1, 0.0);
    prefix2_.assign(n + 1, 0.0);
    const double g0 = samples_[order_[lo]].gf_m;
    for (std::size_t i = 0; i < n; ++i) {
      const double g = samples_[order_[lo + i]].gf_m - g0;
      prefix1_[i + 1] = prefix1_[i] + g;
      prefix2_[i + 1] = prefix2_[i] + g * g;
    }
    for (std::size_t i = W; i + W <= n; ++i) {
      const double mb = (prefix1_[i] - prefix1_[i - W]) / W_, ma = (prefix1_[i + W] - prefix1_[i]) / W_;
      const double ss = (prefix2_[i] - prefix2_[i - W]) - W_ * mb * mb + (prefix2_[i + W] - prefix2_[i]) - W_ * ma * ma;
      step_[order_[lo + i]] = float(ma - mb);
      sigma_[order_[lo + i]] = float(std::sqrt(std::max(0.0, ss) / (2 * W_ - 2) * 2.0 / W_));
    }
  });
}

void GeometryFreeWindowTest::removeEpochMedians() {
  for (std::size_t lo = 0; lo < samples_.size();) {
    std::size_t hi = lo;
    while (hi < samples_.size() && samples_[hi].epoch == samples_[lo].epoch) ++hi;
    for (int f = 1; f < kMaxFreqSlots; ++f) {
      auto inPair = [&](std::size_t k) { return int(samples_[k].series % kMaxFreqSlots) == f && step_[k] != kNoStep; };
      median_.clear();
      for (std::size_t k = lo; k < hi; ++k)
        if (inPair(k)) median_.push_back(step_[k]);
      if (median_.size() < 3) continue;
      const double median = gnss::medianInPlace(median_);
      for (std::size_t k = lo; k < hi; ++k)
        if (inPair(k)) step_[k] = float(step_[k] - median);
    }
    lo = hi;
  }
}

bool GeometryFreeWindowTest::isPeak(std::size_t lo, std::size_t hi, std::size_t i) const {
  // S is a triangle of half-width W around a step: its peak is the slip (the first of equal ones).
  const std::size_t W = std::size_t(W_);
  const float si = step_[order_[i]];
  for (std::size_t j = i > lo + W ? i - W + 1 : lo; j < std::min(hi, i + W); ++j) {
    const float sj = step_[order_[j]];
    if (j != i && sj != kNoStep && (j < i ? std::fabs(sj) >= std::fabs(si) : std::fabs(sj) > std::fabs(si))) return false;
  }
  return true;
}

double GeometryFreeWindowTest::contextSpread(std::size_t lo, std::size_t hi, std::size_t i) {
  // Each side on its own (the larger spread counts): a canyon's onset is a quiet arc before, a
  // noisy one after.
  const std::size_t W = std::size_t(W_), reach = (kContextWindows + 1) * W;
  double spread = 0;
  for (int side = 0; side < 2; ++side) {
    context_.clear();
    const std::size_t from = side == 0 ? (i > lo + reach ? i - reach : lo) : i + W;
    const std::size_t to = side == 0 ? (i + 1 > lo + W ? i + 1 - W : lo) : std::min(hi, i + reach);
    for (std::size_t j = from; j < to; ++j)
      if (step_[order_[j]] != kNoStep) context_.push_back(std::fabs(step_[order_[j]]));
    if (context_.size() < W) return -1.0;
    spread = std::max(spread, 1.4826 * gnss::medianInPlace(context_));
  }
  return spread;
}

std::vector<uint32_t> GeometryFreeWindowTest::findSplits(const MeasurementStore& store) {
  std::vector<uint32_t> splitAt;  // sample indices, in time order per series
  forEachSegment(store, [&](std::size_t lo, std::size_t hi) {
    for (std::size_t i = lo; i < hi; ++i) {
      const float si = step_[order_[i]];
      if (si == kNoStep || std::fabs(si) <= std::max(minStep_m_, kSigmas * sigma_[order_[i]]) || !isPeak(lo, hi, i)) continue;
      const double spread = contextSpread(lo, hi, i);
      if (spread >= 0 && std::fabs(si) > kContextSpreads * spread) splitAt.push_back(order_[i]);
    }
  });
  return splitAt;
}

std::size_t GeometryFreeWindowTest::splitSlot(MeasurementStore& store, std::vector<ArcInfo>& arcs, const Sample& x, int f) const {
  SatelliteRecord& r = store.sats[x.rec];
  if (r.slot[f].arcStartCause) return 0;
  const uint32_t old = r.slot[f].arcId;
  ArcInfo fresh = arcs[old - 1];
  fresh.startCause = kArcGeometryFreeWindow;
  fresh.firstEpoch = x.epoch;
  fresh.numEpochs = 0;
  arcs.push_back(fresh);
  const uint32_t id = uint32_t(arcs.size());
  ArcInfo &before = arcs[old - 1], &after = arcs.back();
  // The old arc's records from the split on become the new arc's (a split is rare: a scan of the
  // arc's epochs is cheap next to the session's); its last record before the split, searched
  // backwards from it.
  uint32_t lastBefore = before.firstEpoch;
  for (std::size_t e = x.epoch; e-- > before.firstEpoch;)
    if (const SatelliteRecord* p = store.find(e, r.sat); p && p->slot[f].arcId == old) {
      lastBefore = uint32_t(e);
      break;
    }
  for (std::size_t e = x.epoch; e <= before.lastEpoch; ++e)
    if (SatelliteRecord* p = store.find(e, r.sat); p && p->slot[f].arcId == old) {
      p->slot[f].arcId = id;
      ++after.numEpochs;
    }
  r.slot[f].arcStartCause = kArcGeometryFreeWindow;
  before.lastEpoch = lastBefore;
  before.numEpochs -= after.numEpochs;
  return 1;
}

void GeometryFreeWindowTest::numberByStart(MeasurementStore& store, std::vector<ArcInfo>& arcs) {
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

}  // namespace gss::rtk
