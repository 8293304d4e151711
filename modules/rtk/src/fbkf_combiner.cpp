#include "gss/rtk/fbkf_combiner.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace gss::rtk {

namespace {

CombinedEpoch fromPass(const TrajectoryEpoch& t) {
  CombinedEpoch c;
  c.time = t.time;
  c.status = t.status;
  c.position_m = t.bestPosition();
  c.covariance_m2 = t.bestCovariance();
  c.ratio = t.ratio;
  c.numSats = t.numSats;
  return c;
}

/** Covariance-weighted mean of two estimates; false if a covariance is singular. */
template <int N>
bool weightedMean(const Eigen::Matrix<double, N, 1>& rf, const Eigen::Matrix<double, N, N>& Cf,
                  const Eigen::Matrix<double, N, 1>& rb, const Eigen::Matrix<double, N, N>& Cb,
                  Eigen::Matrix<double, N, 1>& r, Eigen::Matrix<double, N, N>& C) {
  // C = Cf (Cf + Cb)^-1 Cb, r = rf + Cf (Cf + Cb)^-1 (rb - rf): the information-form mean without
  // inverting the (possibly near-singular, fixed) covariances themselves.
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(Cf + Cb);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, N, N> G = llt.solve(Cf.transpose()).transpose();  // Cf (Cf+Cb)^-1
  r = rf + G * (rb - rf);
  C = G * Cb;
  C = 0.5 * (C + C.transpose());
  return true;
}

/** Float + float with velocity in both passes: the mean of the 6-D states [r; v]. Where neither
 *  pass has measurements (an outage, a canyon with one satellite per system) each one only
 *  extrapolates from its side; the position-only mean then averages two straight lines, while
 *  the velocities and their position correlations bridge the gap the way a smoother does (the
 *  two-filter form of the fixed-interval smoother for the linear dynamics). */
bool weightedMeanWithVelocity(const TrajectoryEpoch& f, const TrajectoryEpoch& b, Eigen::Vector3d& r,
                              Eigen::Matrix3d& C) {
  Eigen::Matrix<double, 6, 1> x;
  Eigen::Matrix<double, 6, 6> P;
  if (!weightedMean<6>(f.floatState(), f.floatStateCovariance(), b.floatState(), b.floatStateCovariance(), x, P))
    return false;
  r = x.head<3>();
  C = P.topLeftCorner<3, 3>();
  return true;
}

/** Fixed + float: is the fix inside the other pass's float covariance (chi-square, 3 dof)? */
bool fixInsideFloat(const TrajectoryEpoch& fix, const TrajectoryEpoch& flt, double chi2) {
  const Eigen::Vector3d d = fix.bestPosition() - flt.floatPosition();
  const Eigen::LLT<Eigen::Matrix3d> llt(unpackCovariance(flt.floatCov_m2) + fix.bestCovariance());
  return llt.info() == Eigen::Success && d.dot(llt.solve(d)) <= chi2;
}

}  // namespace

CombinedEpoch combineEpoch(const TrajectoryEpoch& f, const TrajectoryEpoch& b, const FbkfRules& rules) {
  if (f.status == EpochStatus::None) return fromPass(b);
  if (b.status == EpochStatus::None) return fromPass(f);
  const bool ff = f.status == EpochStatus::Fixed, bf = b.status == EpochStatus::Fixed;
  if (ff != bf) {
    const TrajectoryEpoch &fix = ff ? f : b, &flt = ff ? b : f;
    if (rules.fixFloatChi2 <= 0 || fixInsideFloat(fix, flt, rules.fixFloatChi2)) return fromPass(fix);
    // The fix contradicts the other pass: smooth the two float solutions instead.
    CombinedEpoch c = fromPass(flt);
    c.disagreement = true;
    c.numSats = std::max(f.numSats, b.numSats);
    weightedMean<3>(f.floatPosition(), unpackCovariance(f.floatCov_m2), b.floatPosition(), unpackCovariance(b.floatCov_m2),
                 c.position_m, c.covariance_m2);  // singular: keeps the float pass as is
    return c;
  }
  CombinedEpoch c = fromPass(f);
  c.numSats = std::max(f.numSats, b.numSats);
  c.ratio = std::max(f.ratio, b.ratio);
  const Eigen::Vector3d rf = f.bestPosition(), rb = b.bestPosition();
  const Eigen::Matrix3d Cf = f.bestCovariance(), Cb = b.bestCovariance();
  if (ff) {
    const double tol = std::max(4.0 * std::sqrt(std::max(0.0, (Cf + Cb).trace())), 0.03);
    if ((rf - rb).norm() > tol) {
      CombinedEpoch pick = fromPass(f.ratio >= b.ratio ? f : b);
      pick.status = EpochStatus::Float;
      pick.disagreement = true;
      return pick;
    }
  } else if (rules.floatFloatChi2 > 0) {
    const Eigen::Vector3d d = rf - rb;
    const Eigen::LLT<Eigen::Matrix3d> llt(Cf + Cb);
    if (llt.info() == Eigen::Success && d.dot(llt.solve(d)) > rules.floatFloatChi2) {
      CombinedEpoch pick = fromPass(Cf.trace() <= Cb.trace() ? f : b);
      pick.disagreement = true;
      return pick;
    }
  }
  if (!ff && rules.combineVelocity && f.hasVelocity && b.hasVelocity &&
      weightedMeanWithVelocity(f, b, c.position_m, c.covariance_m2))
    return c;
  if (!weightedMean<3>(rf, Cf, rb, Cb, c.position_m, c.covariance_m2)) return fromPass(f);
  return c;
}

std::vector<CombinedEpoch> combineTrajectories(const FilterTrajectory& fwd, const FilterTrajectory& bwd,
                                               const FbkfRules& rules) {
  uint32_t maxEpoch = 0;
  for (const auto& e : fwd.epochs) maxEpoch = std::max(maxEpoch, e.storeEpoch);
  for (const auto& e : bwd.epochs) maxEpoch = std::max(maxEpoch, e.storeEpoch);
  std::vector<int> fi(std::size_t(maxEpoch) + 1, -1), bi(std::size_t(maxEpoch) + 1, -1);
  for (std::size_t i = 0; i < fwd.epochs.size(); ++i) fi[fwd.epochs[i].storeEpoch] = int(i);
  for (std::size_t i = 0; i < bwd.epochs.size(); ++i) bi[bwd.epochs[i].storeEpoch] = int(i);
  std::vector<CombinedEpoch> out;
  out.reserve(fi.size());
  for (std::size_t e = 0; e < fi.size(); ++e) {
    if (fi[e] < 0 && bi[e] < 0) continue;
    if (fi[e] < 0) out.push_back(fromPass(bwd.epochs[std::size_t(bi[e])]));
    else if (bi[e] < 0) out.push_back(fromPass(fwd.epochs[std::size_t(fi[e])]));
    else out.push_back(combineEpoch(fwd.epochs[std::size_t(fi[e])], bwd.epochs[std::size_t(bi[e])], rules));
  }
  return out;
}

std::vector<CombinedEpoch> singlePass(const FilterTrajectory& t) {
  std::vector<CombinedEpoch> out;
  out.reserve(t.epochs.size());
  for (const auto& e : t.epochs) out.push_back(fromPass(e));
  std::sort(out.begin(), out.end(), [](const CombinedEpoch& a, const CombinedEpoch& b) { return a.time < b.time; });
  return out;
}

}  // namespace gss::rtk
