#pragma once
/** @file gssm_window_stream.h
 *  `--mode gss-window` as a stream: the epochs appended to a rolling MeasurementStore go, a block
 *  at a time (the caller's: e.g. 64 epochs, so that each stage runs on a warm cache), through slip
 *  detection (SlipDetector::detect), the forward filter (RtkFilter::process) and the sliding window
 *  (SlidingWindowSolver::addEpoch), whose sink receives the solutions in time order; then the store
 *  forgets the epochs the window no longer reads (MeasurementStore::dropBefore). Memory is flat in
 *  the session's length: the store holds the window's span and a block (up to about twice that,
 *  amortised compaction), the filter's output one block, and per arc id the arc table (20 bytes)
 *  and a start value (12 bytes).
 *
 *  What the batch window reads from the whole session has a causal substitute here:
 *   - an arc's end (ArcInfo::lastEpoch, which decides when it is marginalised) is known once the
 *     slip detector closes it (a new arc of its satellite-slot, maxOutage_epochs epochs without it,
 *     or finish()); until then it stays in the window's prior;
 *   - a lattice's new pivot, "the arc that lives longest", is an open arc, the one tracked longest
 *     so far;
 *   - an arc's start value is the filter's most converged bias of it up to the epoch it enters the
 *     window (the batch takes the most converged of the whole arc). */
#include <cstddef>
#include <vector>

#include "gss/graph/gssm_options.h"
#include "gss/graph/gssm_window.h"
#include "gss/rtk/filter_trajectory.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/rtk_filter.h"
#include "gss/rtk/rtk_options.h"
#include "gss/rtk/slip_detector.h"

namespace gss::graph {

class WindowStream {
 public:
  /** `store`: the session's store, empty, with its base position and frequencies set (as
   *  MeasurementBuilder::start leaves it); the caller appends epochs and calls process(). See
   *  SlidingWindowSolver for `windowEpochs` and `sink`. */
  WindowStream(const rtk::RtkOptions& rtkOptions, const GssmOptions& options, rtk::MeasurementStore& store,
               int windowEpochs, SlidingWindowSolver::Sink sink);
  /** The epochs appended since the last call: slips, filter, window; then the store drops what
   *  nothing reads any more. */
  void process();
  /** The session has ended: closes the open arcs and flushes the window. */
  void finish();

  /** SlidingWindowSolver::setStatusSink of the stream's window. */
  void setStatusSink(GssmStatusSink sink) { window_.setStatusSink(std::move(sink)); }
  /** The session's arcs so far (ids of the status lines' records). */
  const std::vector<rtk::ArcInfo>& arcs() const { return arcs_; }
  const rtk::FilterStats& filterStats() const { return filter_.stats(); }
  const rtk::SlipCounts& slipCounts() const { return slips_.counts(); }
  std::size_t numArcs() const { return arcs_.size(); }
  const WindowReport& report() const { return window_.report(); }
  /** The largest the rolling store has been (MeasurementStore::bytesUsed). */
  std::size_t peakStoreBytes() const { return peakStoreBytes_; }
  /** Wall time in the filter so far [s]. */
  double filterSeconds() const { return filter_s_; }

 private:
  rtk::MeasurementStore& store_;
  std::vector<rtk::ArcInfo> arcs_;  ///< the session's arcs so far (the window reads them)
  rtk::SlipDetector slips_;
  rtk::RtkFilter filter_;
  rtk::FilterTrajectory block_;  ///< the filter's output of the current block only (capacity reused)
  SlidingWindowSolver window_;
  std::size_t next_ = 0;  ///< the first store epoch not processed yet
  std::size_t peakStoreBytes_ = 0;
  double filter_s_ = 0;
};

}  // namespace gss::graph
