#pragma once
/** @file fbkf_combiner.h
 *  Forward-backward combination of two filter passes, epoch by epoch (rules in doc/filter.md):
 *   - fixed + fixed: if they agree (|d| <= max(4 sqrt(tr(C_f + C_b)), 0.03 m), d = r_f - r_b) the
 *     covariance-weighted mean, fixed; else the one with the larger ratio, marked float (one of the
 *     two fixes is wrong and we cannot tell which);
 *   - fixed + float (either way): the fixed one;
 *   - float + float: the covariance-weighted mean C = (C_f^-1 + C_b^-1)^-1, r = C (C_f^-1 r_f + C_b^-1 r_b);
 *   - one pass without solution: the other one. */
#include <vector>

#include <Eigen/Core>

#include "gss/rtk/filter_trajectory.h"

namespace gss::rtk {

struct CombinedEpoch {
  gnss::GpsTime time;
  EpochStatus status = EpochStatus::None;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();
  float ratio = 0;
  int numSats = 0;
  bool disagreement = false;  ///< both fixed but inconsistent
};

/** One epoch's rule (public for tests). */
CombinedEpoch combineEpoch(const TrajectoryEpoch& f, const TrajectoryEpoch& b);

/** Combines by store epoch; `bwd` may be in reverse order. Epochs absent from one pass come from the other. */
std::vector<CombinedEpoch> combineTrajectories(const FilterTrajectory& fwd, const FilterTrajectory& bwd);

/** A single pass as combined epochs (for writing forward/backward output the same way). */
std::vector<CombinedEpoch> singlePass(const FilterTrajectory& t);

}  // namespace gss::rtk
