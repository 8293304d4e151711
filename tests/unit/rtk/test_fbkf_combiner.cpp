// Forward-backward combination rules (see fbkf_combiner.h and doc/filter.md).
#include <gtest/gtest.h>

#include "gss/rtk/fbkf_combiner.h"

#include <cmath>

#include <Eigen/LU>

namespace gss::rtk {
namespace {

TrajectoryEpoch epoch(EpochStatus st, const Eigen::Vector3d& p, double sigma, float ratio = 0) {
  TrajectoryEpoch e;
  e.status = st;
  e.ratio = ratio;
  const Eigen::Matrix3d C = Eigen::Matrix3d::Identity() * sigma * sigma;
  for (int k = 0; k < 3; ++k) e.floatPos_m[k] = e.fixedPos_m[k] = p[k];
  packCovariance(C, e.floatCov_m2);
  packCovariance(C, e.fixedCov_m2);
  return e;
}

TEST(FbkfCombiner, FixedAndFloatGivesTheFixed) {
  const auto f = epoch(EpochStatus::Float, {1, 2, 3}, 0.5), b = epoch(EpochStatus::Fixed, {1.2, 2, 3}, 0.005, 5);
  const CombinedEpoch c = combineEpoch(f, b);
  EXPECT_EQ(c.status, EpochStatus::Fixed);
  EXPECT_DOUBLE_EQ(c.position_m.x(), 1.2);
  EXPECT_EQ(combineEpoch(b, f).status, EpochStatus::Fixed);
}

TEST(FbkfCombiner, AgreeingFixesAreAveragedByCovariance) {
  const auto f = epoch(EpochStatus::Fixed, {1.000, 2, 3}, 0.004, 10), b = epoch(EpochStatus::Fixed, {1.006, 2, 3}, 0.004, 20);
  const CombinedEpoch c = combineEpoch(f, b);
  EXPECT_EQ(c.status, EpochStatus::Fixed);
  EXPECT_NEAR(c.position_m.x(), 1.003, 1e-9);  // equal covariances: the midpoint
  EXPECT_NEAR(c.covariance_m2(0, 0), 0.5 * 0.004 * 0.004, 1e-10);
  EXPECT_FLOAT_EQ(c.ratio, 20);
}

TEST(FbkfCombiner, DisagreeingFixesGiveTheHigherRatioAsFloat) {
  const auto f = epoch(EpochStatus::Fixed, {1.00, 2, 3}, 0.004, 4), b = epoch(EpochStatus::Fixed, {1.19, 2, 3}, 0.004, 9);
  const CombinedEpoch c = combineEpoch(f, b);
  EXPECT_EQ(c.status, EpochStatus::Float);
  EXPECT_TRUE(c.disagreement);
  EXPECT_DOUBLE_EQ(c.position_m.x(), 1.19);
}

TEST(FbkfCombiner, FloatsAreSmoothedByInformationWeights) {
  // sigma_f = 0.1, sigma_b = 0.2: weights 4:1 -> x = (4*1.0 + 1*1.5)/5 = 1.1, var = 1/(100+25).
  const auto f = epoch(EpochStatus::Float, {1.0, 2, 3}, 0.1), b = epoch(EpochStatus::Float, {1.5, 2, 3}, 0.2);
  const CombinedEpoch c = combineEpoch(f, b);
  EXPECT_EQ(c.status, EpochStatus::Float);
  EXPECT_NEAR(c.position_m.x(), 1.1, 1e-9);
  EXPECT_NEAR(c.covariance_m2(0, 0), 1.0 / 125.0, 1e-8);  // covariances are stored as floats
}

TEST(FbkfCombiner, MissingPassUsesTheOther) {
  const auto f = epoch(EpochStatus::None, {0, 0, 0}, 1), b = epoch(EpochStatus::Float, {1, 2, 3}, 0.3);
  EXPECT_EQ(combineEpoch(f, b).status, EpochStatus::Float);
  EXPECT_DOUBLE_EQ(combineEpoch(f, b).position_m.z(), 3.0);
}

TEST(FbkfCombiner, FixOutsideTheOtherFloatIsSmoothedAsFloat) {
  // Backward float sigma 0.5 m; the forward fix 3 m away: d^2 / (0.25 + 1e-4) = 36 per axis > 16.3.
  const auto f = epoch(EpochStatus::Fixed, {4.0, 2, 3}, 0.01, 5), b = epoch(EpochStatus::Float, {1.0, 2, 3}, 0.5);
  EXPECT_EQ(combineEpoch(f, b).status, EpochStatus::Fixed);  // rule off by default
  const CombinedEpoch c = combineEpoch(f, b, FbkfRules{16.3, 0});
  EXPECT_EQ(c.status, EpochStatus::Float);
  EXPECT_TRUE(c.disagreement);
  // Floats of both passes (the fixed epoch's float is the same 4.0 with sigma 0.01): weighted mean.
  EXPECT_NEAR(c.position_m.x(), (4.0 / 1e-4 + 1.0 / 0.25) / (1 / 1e-4 + 1 / 0.25), 1e-6);
  // 1 m away: 1 / 0.2501 = 4 < 16.3, the fix is kept.
  const auto near = epoch(EpochStatus::Fixed, {2.0, 2, 3}, 0.01, 5);
  EXPECT_EQ(combineEpoch(near, b, FbkfRules{16.3, 0}).status, EpochStatus::Fixed);
  EXPECT_EQ(combineEpoch(b, near, FbkfRules{16.3, 0}).status, EpochStatus::Fixed);
}

/** White-acceleration (PSD q per axis) transition and process noise over dt (dt < 0: backwards,
 *  as the backward pass predicts). */
Eigen::Matrix<double, 6, 6> transition(double dt) {
  Eigen::Matrix<double, 6, 6> F = Eigen::Matrix<double, 6, 6>::Identity();
  F.topRightCorner<3, 3>() = dt * Eigen::Matrix3d::Identity();
  return F;
}
Eigen::Matrix<double, 6, 6> processNoise(double dt, double q) {
  const double a = std::fabs(dt);
  Eigen::Matrix<double, 6, 6> Q;
  Q << a * a * a / 3 * Eigen::Matrix3d::Identity(), dt * a / 2 * Eigen::Matrix3d::Identity(),
      dt * a / 2 * Eigen::Matrix3d::Identity(), a * Eigen::Matrix3d::Identity();
  return q * Q;
}
TrajectoryEpoch floatWithVelocity(const Eigen::Matrix<double, 6, 1>& x, const Eigen::Matrix<double, 6, 6>& P) {
  TrajectoryEpoch e;
  e.status = EpochStatus::Float;
  for (int k = 0; k < 3; ++k) e.floatPos_m[k] = x[k];
  packCovariance(P.topLeftCorner<3, 3>(), e.floatCov_m2);
  e.setFloatVelocity(x.tail<3>(), P.bottomRightCorner<3, 3>(), P.topRightCorner<3, 3>());
  return e;
}

TEST(FbkfCombiner, VelocityBridgesAnOutageAsTheSmootherDoes) {
  // A rover stands at the origin until t = 0, then accelerates uniformly along x to 10 m/s at
  // t = T = 100 s; no measurement in between. Forward: both known at 0 (1 cm, 1 cm/s) and
  // predicted to t; backward: known at T and predicted back to t.
  const double T = 100, t = 50, q = 0.5, a = 10.0 / T;
  Eigen::Matrix<double, 6, 1> x0 = Eigen::Matrix<double, 6, 1>::Zero(), xT = x0;
  xT[0] = a * T * T / 2;
  xT[3] = a * T;
  const Eigen::Matrix<double, 6, 6> P0 = 1e-4 * Eigen::Matrix<double, 6, 6>::Identity();
  const auto Ff = transition(t), Fb = transition(t - T);
  const Eigen::Matrix<double, 6, 1> xf = Ff * x0, xb = Fb * xT;
  const Eigen::Matrix<double, 6, 6> Pf = Ff * P0 * Ff.transpose() + processNoise(t, q);
  const Eigen::Matrix<double, 6, 6> Pb = Fb * P0 * Fb.transpose() + processNoise(t - T, q);
  const TrajectoryEpoch f = floatWithVelocity(xf, Pf), b = floatWithVelocity(xb, Pb);

  // The exact smoother: the forward prediction conditioned on the state at T (a Kalman update
  // with H = F(T - t), R = P0 + Q(T - t)).
  const Eigen::Matrix<double, 6, 6> H = transition(T - t), R = P0 + processNoise(T - t, q);
  const Eigen::Matrix<double, 6, 6> S = H * Pf * H.transpose() + R;
  const Eigen::Matrix<double, 6, 6> K = Pf * H.transpose() * S.inverse();
  const Eigen::Matrix<double, 6, 1> xs = xf + K * (xT - H * xf);
  const Eigen::Matrix<double, 6, 6> Ps = Pf - K * H * Pf;

  const CombinedEpoch c = combineEpoch(f, b, FbkfRules{0, 0, true});
  EXPECT_EQ(c.status, EpochStatus::Float);
  EXPECT_NEAR((c.position_m - xs.head<3>()).norm(), 0.0, 1e-3 * xT[0]);  // float storage
  EXPECT_NEAR(c.covariance_m2(0, 0), Ps(0, 0), 1e-3 * Ps(0, 0));
  // Truth a t^2 / 2 = 125 m: the position-only mean of two straight lines is 125 m off (both end
  // at 0 m), the bridge within a fifth of that.
  const double truth = a * t * t / 2;
  EXPECT_NEAR(combineEpoch(f, b).position_m.x(), 0.0, 1e-3);
  EXPECT_LT(std::fabs(c.position_m.x() - truth), 0.2 * truth);
  // Without velocity in one pass: the positions alone.
  TrajectoryEpoch noVelocity = b;
  noVelocity.hasVelocity = false;
  EXPECT_NEAR(combineEpoch(f, noVelocity, FbkfRules{0, 0, true}).position_m.x(), 0.0, 1e-3);
}

TEST(FbkfCombiner, CombinesTrajectoriesByStoreEpoch) {
  FilterTrajectory fwd, bwd;
  for (uint32_t e = 0; e < 3; ++e) {
    auto te = epoch(EpochStatus::Float, {double(e), 0, 0}, 0.1);
    te.storeEpoch = e;
    te.time = gnss::GpsTime::fromSeconds(1000 + e);
    fwd.epochs.push_back(te);
  }
  for (int e = 2; e >= 0; --e) {
    auto te = epoch(EpochStatus::Float, {double(e) + 0.2, 0, 0}, 0.1);
    te.storeEpoch = uint32_t(e);
    te.time = gnss::GpsTime::fromSeconds(1000 + e);
    bwd.epochs.push_back(te);
  }
  const auto c = combineTrajectories(fwd, bwd);
  ASSERT_EQ(c.size(), 3u);
  for (int e = 0; e < 3; ++e) EXPECT_NEAR(c[std::size_t(e)].position_m.x(), e + 0.1, 1e-9);
}

}  // namespace
}  // namespace gss::rtk
