#include "gss/graph/gssm_segments.h"

#include <algorithm>

namespace gss::graph {

std::vector<GssmSegment> planGssmSegments(std::size_t n, std::size_t segmentEpochs, std::size_t overlapEpochs) {
  if (segmentEpochs == 0 || n <= segmentEpochs) return {GssmSegment{0, n, 0, n}};
  const std::size_t count = (n + segmentEpochs - 1) / segmentEpochs;
  std::vector<GssmSegment> plan(count);
  for (std::size_t k = 0; k < count; ++k) {
    GssmSegment& s = plan[k];
    s.outBegin = n * k / count;
    s.outEnd = n * (k + 1) / count;
    s.begin = s.outBegin - std::min(s.outBegin, overlapEpochs);
    s.end = std::min(n, s.outEnd + overlapEpochs);
  }
  return plan;
}

SegmentedGssmSolver::SegmentedGssmSolver(const rtk::RtkOptions& rtkOptions, const GssmOptions& options,
                                         const rtk::MeasurementStore& store)
    : rtkOptions_(rtkOptions), options_(options), store_(store) {}

std::vector<rtk::CombinedEpoch> SegmentedGssmSolver::solve(const rtk::FilterTrajectory& forward,
                                                          const std::vector<rtk::ArcInfo>& arcs) {
  const std::vector<GssmSegment> plan =
      planGssmSegments(forward.epochs.size(), options_.segmentEpochs, options_.segmentOverlapEpochs);
  report_ = GssmReport{};
  if (plan.size() == 1) {
    GssmSolver solver(rtkOptions_, options_, store_);
    std::vector<rtk::CombinedEpoch> out = solver.solve(forward, arcs);
    report_ = solver.report();
    return out;
  }
  report_.segments = 0;
  std::vector<rtk::CombinedEpoch> out;
  out.reserve(forward.epochs.size());
  // The output range of a segment in solution times (what CombinedEpoch carries): from its first
  // epoch's to the next segment's first epoch's.
  auto timeOf = [&](std::size_t i) { return store_.epoch(forward.epochs[i].storeEpoch).solutionTime; };
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const GssmSegment& seg = plan[k];
    std::vector<rtk::CombinedEpoch> part;
    {
      GssmSolver solver(rtkOptions_, options_, store_);  // its graph is released at the end of the segment
      part = solver.solve(forward.slice(seg.begin, seg.end), arcs);
      report_.add(solver.report());
    }
    const bool last = k + 1 == plan.size();
    const gnss::GpsTime from = timeOf(seg.outBegin), to = last ? gnss::GpsTime{} : timeOf(seg.outEnd);
    for (const rtk::CombinedEpoch& c : part)
      if (!(c.time < from) && (last || c.time < to)) out.push_back(c);
  }
  return out;
}

}  // namespace gss::graph
