#pragma once
/** @file gssm_segments.h
 *  The global GSSM of a long session in overlapping segments (`--mode gss` with
 *  GssmOptions::segmentEpochs): each segment is a whole GssmSolver run (float passes, reweighting,
 *  AR in the graph, marginals) on the forward filter's epochs of its range; the output of an epoch
 *  comes from the one segment whose output range holds it, where the graph extends
 *  segmentOverlapEpochs beyond it on both sides. The graph's memory (edges, H, its factor: ~10 kB
 *  per 1 Hz epoch, 1.1 GB for a day) is then that of one segment; the measurement store and the
 *  filter's trajectory stay whole. An arc crossing a cut is two independent ambiguity vertices, one
 *  per graph: each segment only loses the data beyond its own overlap. */
#include <cstddef>
#include <vector>

#include "gss/graph/gssm_options.h"
#include "gss/graph/gssm_solver.h"
#include "gss/rtk/fbkf_combiner.h"
#include "gss/rtk/filter_trajectory.h"
#include "gss/rtk/measurement_store.h"

namespace gss::graph {

/** Forward-trajectory epoch indices of one segment: its graph spans [begin, end), its output is
 *  [outBegin, outEnd). */
struct GssmSegment {
  std::size_t begin = 0, end = 0, outBegin = 0, outEnd = 0;
};

/** `n` epochs cut into ceil(n / segmentEpochs) output ranges of equal length (+-1), each graph
 *  extended by `overlapEpochs` on either side within [0, n). One segment [0, n) when segmentEpochs
 *  is 0 or n <= segmentEpochs. */
std::vector<GssmSegment> planGssmSegments(std::size_t n, std::size_t segmentEpochs, std::size_t overlapEpochs);

class SegmentedGssmSolver {
 public:
  SegmentedGssmSolver(const rtk::RtkOptions& rtkOptions, const GssmOptions& options, const rtk::MeasurementStore& store);

  /** As GssmSolver::solve, one epoch per position in time order; a single segment is exactly
   *  GssmSolver::solve. */
  std::vector<rtk::CombinedEpoch> solve(const rtk::FilterTrajectory& forward, const std::vector<rtk::ArcInfo>& arcs);

  /** The segments' reports added up (GssmReport::add). */
  const GssmReport& report() const { return report_; }

 private:
  const rtk::RtkOptions& rtkOptions_;
  const GssmOptions& options_;
  const rtk::MeasurementStore& store_;
  GssmReport report_;
};

}  // namespace gss::graph
