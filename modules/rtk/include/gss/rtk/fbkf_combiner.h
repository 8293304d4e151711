#pragma once
/** @file fbkf_combiner.h
 *  Forward-backward combination of two filter passes, epoch by epoch (rules in doc/filter.md):
 *   - fixed + fixed: if they agree (|d| <= max(4 sqrt(tr(C_f + C_b)), 0.03 m), d = r_f - r_b) the
 *     covariance-weighted mean, fixed; else the one with the larger ratio, marked float (one of the
 *     two fixes is wrong and we cannot tell which);
 *   - fixed + float (either way): the fixed one; with fixFloatChi2 > 0 only if the fix lies inside the
 *     other pass's float covariance (d^T (C_float + C_fix)^-1 d <= fixFloatChi2, d = r_fix - r_float),
 *     else the weighted mean of the two float solutions, marked float (a disagreement);
 *   - float + float: the covariance-weighted mean C = (C_f^-1 + C_b^-1)^-1, r = C (C_f^-1 r_f + C_b^-1 r_b),
 *     of the positions, or with combineVelocity and a velocity state in both passes of the 6-D
 *     states [r; v] (its position part);
 *     with floatFloatChi2 > 0, if d^T (C_f + C_b)^-1 d exceeds it (d = r_f - r_b: the two floats are
 *     inconsistent, one followed NLOS code), the pass with the smaller tr(C), marked a disagreement;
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

/** Optional consistency tests of the combination (0 = off; chi-square thresholds, 3 dof). */
struct FbkfRules {
  double fixFloatChi2 = 0;    ///< fixed + float: keep the fix only inside the other pass's float
  double floatFloatChi2 = 0;  ///< float + float: above this, the tighter pass instead of the mean
  bool combineVelocity = false;  ///< float + float: the mean of position and velocity together (RtkOptions: on)
};

/** One epoch's rule (public for tests). */
CombinedEpoch combineEpoch(const TrajectoryEpoch& f, const TrajectoryEpoch& b, const FbkfRules& rules = {});

/** Combines by store epoch; `bwd` may be in reverse order. Epochs absent from one pass come from the other. */
std::vector<CombinedEpoch> combineTrajectories(const FilterTrajectory& fwd, const FilterTrajectory& bwd,
                                               const FbkfRules& rules = {});

/** A single pass as combined epochs (for writing forward/backward output the same way). */
std::vector<CombinedEpoch> singlePass(const FilterTrajectory& t);

}  // namespace gss::rtk
