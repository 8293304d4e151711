#include "gss/rtk/rtk_processor.h"

namespace gss::rtk {

FilterTrajectory runPass(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                         PassDirection dir, FilterStats* stats, TrajectoryDetail detail, const PassProgress& progress) {
  FilterTrajectory t;
  t.backward = dir == PassDirection::Backward;
  t.arcs = arcs;
  t.epochs.reserve(store.size());
  RtkFilter filter(opt, store);
  filter.setDetail(detail);
  const std::size_t n = store.size();
  for (std::size_t k = 0; k < n; ++k) {
    filter.process(t.backward ? n - 1 - k : k, t);
    if (progress && (k & 63) == 63) progress(k + 1);
  }
  if (progress) progress(n);
  if (stats) *stats = filter.stats();
  return t;
}

FilterTrajectory runPass(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                         PassDirection dir, FilterStats* stats, bool details, const PassProgress& progress) {
  return runPass(opt, store, arcs, dir, stats, details ? TrajectoryDetail::Graph : TrajectoryDetail::Summary, progress);
}

}  // namespace gss::rtk
