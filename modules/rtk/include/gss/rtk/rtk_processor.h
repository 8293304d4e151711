#pragma once
/** @file rtk_processor.h
 *  Runs the session: slip detection on the prepared store, then the forward and/or backward
 *  filter pass (the same RtkFilter, time reversed for backward). */
#include <functional>
#include <vector>

#include "gss/rtk/filter_trajectory.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/rtk_filter.h"
#include "gss/rtk/rtk_options.h"
#include "gss/rtk/slip_detector.h"

namespace gss::rtk {

enum class PassDirection : uint8_t { Forward, Backward };

/** Called with the number of epochs processed so far (progress display). */
using PassProgress = std::function<void(std::size_t)>;

/** Runs one pass over the whole store (arcs must already be assigned by SlipDetector), keeping
 *  `detail` besides the per-epoch summary (see TrajectoryDetail). */
FilterTrajectory runPass(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                         PassDirection dir, FilterStats* stats = nullptr, TrajectoryDetail detail = TrajectoryDetail::Full,
                         const PassProgress& progress = {});
/** Called after each epoch of a pass with the trajectory and the epoch just appended, whose DDs
 *  (every one, Full detail) are out.dds[te.firstDd, te.firstDd + te.numDd). */
using EpochObserver = std::function<void(const FilterTrajectory& out, const TrajectoryEpoch& te)>;

/** A Summary pass that shows each epoch's DDs to `observe` before dropping them: per-epoch output
 *  (--sat-status) streams while the trajectory stays as small as a plain Summary pass. */
FilterTrajectory runPass(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                         PassDirection dir, FilterStats* stats, const EpochObserver& observe,
                         const PassProgress& progress = {});
/** A pass of `detail` whose trajectory `afterEpoch` sees as it grows, after each epoch (in the
 *  pass's thread: a consumer such as the segmented graph copies what it needs there). */
FilterTrajectory runPass(const RtkOptions& opt, const MeasurementStore& store, const std::vector<ArcInfo>& arcs,
                         PassDirection dir, FilterStats* stats, TrajectoryDetail detail, const EpochObserver& afterEpoch,
                         const PassProgress& progress = {});

}  // namespace gss::rtk
