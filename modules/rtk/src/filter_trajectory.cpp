#include "gss/rtk/filter_trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gss::rtk {

void ArcStartValues::offer(const BiasRecord& b) {
  if (b.arcId == 0) return;
  if (b.arcId >= std_cyc_.size()) {
    const std::size_t n = std::max<std::size_t>(b.arcId + 1, 2 * std_cyc_.size());  // amortised growth
    value_cyc_.resize(n, std::numeric_limits<double>::quiet_NaN());
    std_cyc_.resize(n, std::numeric_limits<float>::infinity());
  }
  if (b.std_cyc < std_cyc_[b.arcId]) {
    std_cyc_[b.arcId] = b.std_cyc;
    value_cyc_[b.arcId] = b.value_cyc;
  }
}

double ArcStartValues::value_cyc(uint32_t arcId) const {
  return arcId < value_cyc_.size() ? value_cyc_[arcId] : std::numeric_limits<double>::quiet_NaN();
}

void packCovariance(const Eigen::Matrix3d& c, PackedCov out) {
  out[0] = float(c(0, 0));
  out[1] = float(c(1, 1));
  out[2] = float(c(2, 2));
  out[3] = float(c(0, 1));
  out[4] = float(c(1, 2));
  out[5] = float(c(2, 0));
}

Eigen::Matrix3d unpackCovariance(const PackedCov c) {
  Eigen::Matrix3d m;
  m << c[0], c[3], c[5], c[3], c[1], c[4], c[5], c[4], c[2];
  return m;
}

Eigen::Matrix<double, 6, 1> TrajectoryEpoch::floatState() const {
  Eigen::Matrix<double, 6, 1> x;
  x << floatPos_m[0], floatPos_m[1], floatPos_m[2], floatVel_mps[0], floatVel_mps[1], floatVel_mps[2];
  return x;
}

Eigen::Matrix<double, 6, 6> TrajectoryEpoch::floatStateCovariance() const {
  Eigen::Matrix<double, 6, 6> c;
  c.topLeftCorner<3, 3>() = unpackCovariance(floatCov_m2);
  c.bottomRightCorner<3, 3>() = unpackCovariance(floatVelCov_m2ps2);
  c.topRightCorner<3, 3>() = Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(floatPosVelCov_m2ps).cast<double>();
  c.bottomLeftCorner<3, 3>() = c.topRightCorner<3, 3>().transpose();
  return c;
}

void TrajectoryEpoch::setFloatVelocity(const Eigen::Vector3d& velocity_mps, const Eigen::Matrix3d& velocityCov_m2ps2,
                                       const Eigen::Matrix3d& positionVelocityCov_m2ps) {
  hasVelocity = true;
  for (int k = 0; k < 3; ++k) floatVel_mps[k] = float(velocity_mps[k]);
  packCovariance(velocityCov_m2ps2, floatVelCov_m2ps2);
  Eigen::Map<Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> pv(floatPosVelCov_m2ps);
  pv = positionVelocityCov_m2ps.cast<float>();
}

void FilterTrajectory::reserve(std::size_t numEpochs, std::size_t ddPerEpoch) {
  epochs.reserve(numEpochs);
  dds.reserve(numEpochs * ddPerEpoch);
  fixes.reserve(numEpochs * ddPerEpoch / 4);
  biases.reserve(numEpochs * ddPerEpoch / 2);
}

std::size_t FilterTrajectory::bytesUsed() const {
  return epochs.capacity() * sizeof(TrajectoryEpoch) + dds.capacity() * sizeof(DdRecord) +
         fixes.capacity() * sizeof(FixedAmbiguity) + biases.capacity() * sizeof(BiasRecord) +
         arcs.capacity() * sizeof(ArcInfo);
}

double FilterTrajectory::fixRate() const {
  std::size_t sol = 0, fix = 0;
  for (const auto& e : epochs) {
    if (e.status == EpochStatus::None) continue;
    ++sol;
    fix += e.status == EpochStatus::Fixed;
  }
  return sol ? double(fix) / double(sol) : 0.0;
}

FilterTrajectory FilterTrajectory::slice(std::size_t begin, std::size_t end) const {
  end = std::min(end, epochs.size());
  begin = std::min(begin, end);
  FilterTrajectory out;
  out.backward = backward;
  out.epochs.assign(epochs.begin() + std::ptrdiff_t(begin), epochs.begin() + std::ptrdiff_t(end));
  for (TrajectoryEpoch& te : out.epochs) {
    const uint32_t firstDd = uint32_t(out.dds.size()), firstFix = uint32_t(out.fixes.size());
    const std::size_t dd0 = std::min<std::size_t>(te.firstDd, dds.size()), fix0 = std::min<std::size_t>(te.firstFix, fixes.size());
    const std::size_t dd1 = std::min(dd0 + te.numDd, dds.size()), fix1 = std::min(fix0 + te.numFix, fixes.size());
    out.dds.insert(out.dds.end(), dds.begin() + std::ptrdiff_t(dd0), dds.begin() + std::ptrdiff_t(dd1));
    out.fixes.insert(out.fixes.end(), fixes.begin() + std::ptrdiff_t(fix0), fixes.begin() + std::ptrdiff_t(fix1));
    te.firstDd = firstDd;
    te.numDd = uint16_t(dd1 - dd0);
    te.firstFix = firstFix;
    te.numFix = uint16_t(fix1 - fix0);
  }
  out.biases = biases;
  out.arcs = arcs;
  return out;
}

}  // namespace gss::rtk
