#include "gss/graph/gssm_window_stream.h"

#include <algorithm>
#include <chrono>

namespace gss::graph {

WindowStream::WindowStream(const rtk::RtkOptions& rtkOptions, const GssmOptions& options, rtk::MeasurementStore& store,
                           int windowEpochs, SlidingWindowSolver::Sink sink)
    : store_(store),
      slips_(rtkOptions),
      filter_(rtkOptions, store),
      window_(rtkOptions, options, store, arcs_, windowEpochs, {}, std::move(sink)) {
  // Full: the block's bias states (the start values) and its gated DDs; cleared every block.
  filter_.setDetail(rtk::TrajectoryDetail::Full);
  slips_.reset();
}

void WindowStream::process() {
  const std::size_t first = next_, last = store_.size();
  if (first == last) return;
  for (std::size_t e = first; e < last; ++e) slips_.detect(e, store_, arcs_);
  block_.epochs.clear();
  block_.dds.clear();
  block_.fixes.clear();
  block_.biases.clear();
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t e = first; e < last; ++e) filter_.process(e, block_);
  filter_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The filter runs ahead of the window by the block: an arc's start value is its best bias so far.
  for (const rtk::BiasRecord& b : block_.biases) window_.startValues().offer(b);
  for (std::size_t i = 0; i < block_.epochs.size(); ++i) window_.addEpoch(block_, i);
  next_ = last;
  peakStoreBytes_ = std::max(peakStoreBytes_, store_.bytesUsed());
  store_.dropBefore(std::min(window_.oldestStoreEpoch(), next_));
}

void WindowStream::finish() {
  process();
  slips_.finish(arcs_);
  window_.finish();
}

}  // namespace gss::graph
