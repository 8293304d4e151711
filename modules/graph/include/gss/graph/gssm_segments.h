#pragma once
/** @file gssm_segments.h
 *  The global GSSM of a long session in overlapping segments (`--mode gss` with
 *  GssmOptions::segmentEpochs): each segment is a whole GssmSolver run (float passes, reweighting,
 *  AR in the graph, marginals) on the forward filter's epochs of its range; the output of an epoch
 *  comes from the one segment whose output range holds it, where the graph extends
 *  segmentOverlapEpochs beyond it on both sides. The graph's memory (edges, H, its factor: ~10 kB
 *  per 1 Hz epoch, 1.1 GB for a day) is then that of the segments being solved; the measurement
 *  store and the filter's trajectory stay whole. An arc crossing a cut is two independent
 *  ambiguity vertices, one per graph: each segment only loses the data beyond its own overlap.
 *
 *  The segments are solved while the forward pass goes on: the pass hands each segment over as
 *  soon as it has processed the segment's last epoch (epochDone, in the pass's thread), and worker
 *  threads solve them in order. The slice handed over is the trajectory as it is then: each arc's
 *  start value is its most converged filter state up to the segment's end. */
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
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
  /** Plans the segments of a forward pass over the whole `store` (one trajectory epoch per store
   *  epoch) and starts GssmOptions::segmentThreads workers when there is more than one. */
  SegmentedGssmSolver(const rtk::RtkOptions& rtkOptions, const GssmOptions& options, const rtk::MeasurementStore& store,
                      const std::vector<rtk::ArcInfo>& arcs);
  ~SegmentedGssmSolver();
  SegmentedGssmSolver(const SegmentedGssmSolver&) = delete;
  SegmentedGssmSolver& operator=(const SegmentedGssmSolver&) = delete;

  /** After each epoch of the forward pass (its rtk::EpochObserver), with the trajectory so far. */
  void epochDone(const rtk::FilterTrajectory& soFar);
  /** With the finished forward pass: waits for the segments (or solves the one graph), then one
   *  epoch per position in time order. A worker's exception is rethrown here. */
  std::vector<rtk::CombinedEpoch> finish(const rtk::FilterTrajectory& forward);

  std::size_t numSegments() const { return plan_.size(); }
  /** Every position's status in time order, from finish() (GssmSolver::setStatusSink; segments:
   *  each one's held until finish, then its output range's). Set it before the first epochDone. */
  void setStatusSink(GssmStatusSink sink) {
    statusSink_ = std::move(sink);
    statusParts_.assign(plan_.size(), {});
  }
  /** The segments' reports added up (GssmReport::add); valid after finish(). */
  const GssmReport& report() const { return report_; }

 private:
  struct Task {
    std::size_t segment;
    rtk::FilterTrajectory slice;
  };
  void work();
  /** Ends the workers once the queue is empty (`drain`) or after the segments in hand. */
  void stopWorkers(bool drain);

  const rtk::RtkOptions rtkOptions_;  // copies (as GssmSolver's): the workers outlive a temporary
  const GssmOptions options_;
  const rtk::MeasurementStore& store_;  ///< read by the workers: must outlive finish()
  const std::vector<rtk::ArcInfo>& arcs_;
  std::vector<GssmSegment> plan_;
  std::size_t nextHandOver_ = 0;  ///< the next segment the pass hands over
  std::vector<std::vector<rtk::CombinedEpoch>> parts_;
  GssmStatusSink statusSink_;
  std::vector<std::vector<GssmEpochStatus>> statusParts_;  ///< per segment (each worker its own)
  std::vector<GssmReport> reports_;
  std::vector<std::exception_ptr> errors_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Task> queue_;
  bool closed_ = false;
  std::vector<std::thread> workers_;
  GssmReport report_;
};

}  // namespace gss::graph
