#include "gss/rtk/rtk_processor.h"

namespace gss::rtk {

namespace {

/** The pass loop; with `observe`, the filter records every DD (Full) and each epoch's records are
 *  cut again after the observer has seen them, leaving a Summary trajectory; `afterEpoch` sees the
 *  trajectory of `detail` as it grows. */
FilterTrajectory runPassLoop(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                             PassDirection dir, FilterStats* stats, TrajectoryDetail detail,
                             const EpochObserver* observe, const PassProgress& progress,
                             const EpochObserver* afterEpoch = nullptr) {
  FilterTrajectory t;
  t.backward = dir == PassDirection::Backward;
  t.arcs = arcs;
  t.epochs.reserve(store.size());
  RtkFilter filter(opt, store);
  filter.setDetail(observe ? TrajectoryDetail::Full : detail);
  const std::size_t n = store.size();
  for (std::size_t k = 0; k < n; ++k) {
    filter.process(t.backward ? n - 1 - k : k, t);
    if (observe) {
      TrajectoryEpoch& te = t.epochs.back();
      (*observe)(t, te);
      t.dds.resize(te.firstDd);  // the capacity stays: no allocation once the largest epoch was seen
      t.fixes.resize(te.firstFix);
      t.biases.resize(te.firstBias);
      te.numDd = te.numFix = te.numBias = 0;
    }
    if (afterEpoch) (*afterEpoch)(t, t.epochs.back());
    if (progress && (k & 63) == 63) progress(k + 1);
  }
  if (progress) progress(n);
  if (stats) *stats = filter.stats();
  return t;
}

}  // namespace

FilterTrajectory runPass(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                         PassDirection dir, FilterStats* stats, TrajectoryDetail detail, const PassProgress& progress) {
  return runPassLoop(opt, store, arcs, dir, stats, detail, nullptr, progress);
}

FilterTrajectory runPass(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                         PassDirection dir, FilterStats* stats, const EpochObserver& observe,
                         const PassProgress& progress) {
  return runPassLoop(opt, store, arcs, dir, stats, TrajectoryDetail::Summary, observe ? &observe : nullptr, progress);
}

FilterTrajectory runPass(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                         PassDirection dir, FilterStats* stats, TrajectoryDetail detail, const EpochObserver& afterEpoch,
                         const PassProgress& progress) {
  return runPassLoop(opt, store, arcs, dir, stats, detail, nullptr, progress, afterEpoch ? &afterEpoch : nullptr);
}

}  // namespace gss::rtk
