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
                                         const rtk::MeasurementStore& store, const std::vector<rtk::ArcInfo>& arcs)
    : rtkOptions_(rtkOptions),
      options_(options),
      store_(store),
      arcs_(arcs),
      plan_(planGssmSegments(store.size(), options.segmentEpochs, options.segmentOverlapEpochs)),
      parts_(plan_.size()),
      reports_(plan_.size()),
      errors_(plan_.size()) {
  if (plan_.size() < 2) return;
  const int threads = std::max(1, options_.segmentThreads);
  for (int t = 0; t < threads; ++t) workers_.emplace_back([this] { work(); });
}

SegmentedGssmSolver::~SegmentedGssmSolver() { stopWorkers(false); }

void SegmentedGssmSolver::stopWorkers(bool drain) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    if (!drain) queue_.clear();  // unwinding (finish() not reached): only the segments in hand end
  }
  ready_.notify_all();
  for (std::thread& t : workers_)
    if (t.joinable()) t.join();
  workers_.clear();
}

void SegmentedGssmSolver::epochDone(const rtk::FilterTrajectory& soFar) {
  if (plan_.size() < 2 || nextHandOver_ >= plan_.size() || soFar.epochs.size() < plan_[nextHandOver_].end) return;
  const std::size_t k = nextHandOver_++;
  Task task{k, soFar.slice(plan_[k].begin, plan_[k].end)};
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(std::move(task));
  }
  ready_.notify_one();
}

void SegmentedGssmSolver::work() {
  for (;;) {
    Task task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready_.wait(lock, [this] { return closed_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closed and drained
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    try {
      GssmSolver solver(rtkOptions_, options_, store_);  // its graph is released with it
      if (statusSink_) {
        std::vector<GssmEpochStatus>& mine = statusParts_[task.segment];
        solver.setStatusSink([&mine](const GssmEpochStatus& e) { mine.push_back(e); });
      }
      parts_[task.segment] = solver.solve(task.slice, arcs_);
      reports_[task.segment] = solver.report();
    } catch (...) {
      errors_[task.segment] = std::current_exception();
    }
  }
}

std::vector<rtk::CombinedEpoch> SegmentedGssmSolver::finish(const rtk::FilterTrajectory& forward) {
  report_ = GssmReport{};
  if (plan_.size() < 2) {
    GssmSolver solver(rtkOptions_, options_, store_);
    solver.setStatusSink(statusSink_);
    std::vector<rtk::CombinedEpoch> out = solver.solve(forward, arcs_);
    report_ = solver.report();
    return out;
  }
  while (nextHandOver_ < plan_.size()) {  // a pass shorter than planned (none is): what is left
    const std::size_t k = nextHandOver_++;
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(Task{k, forward.slice(plan_[k].begin, plan_[k].end)});
  }
  stopWorkers(true);  // the workers drain the queue, then end
  for (const std::exception_ptr& e : errors_)
    if (e) std::rethrow_exception(e);

  report_.segments = 0;
  std::vector<rtk::CombinedEpoch> out;
  out.reserve(forward.epochs.size());
  // The output range of a segment in solution times (what CombinedEpoch carries): from its first
  // epoch's to the next segment's first epoch's.
  auto timeOf = [&](std::size_t i) { return store_.epoch(forward.epochs[i].storeEpoch).solutionTime; };
  for (std::size_t k = 0; k < plan_.size(); ++k) {
    report_.add(reports_[k]);
    const bool last = k + 1 == plan_.size();
    const gnss::GpsTime from = timeOf(plan_[k].outBegin), to = last ? gnss::GpsTime{} : timeOf(plan_[k].outEnd);
    auto inRange = [&](const rtk::CombinedEpoch& c) { return !(c.time < from) && (last || c.time < to); };
    for (const rtk::CombinedEpoch& c : parts_[k])
      if (inRange(c)) out.push_back(c);
    parts_[k] = {};
    if (statusSink_) {
      for (const GssmEpochStatus& e : statusParts_[k])
        if (inRange(e.epoch)) statusSink_(e);
      statusParts_[k] = {};
    }
  }
  return out;
}

}  // namespace gss::graph
