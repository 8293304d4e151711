// Partial AR in the decorrelated space (gssm_partial_ar.h): a strong set resolves whole, a weak
// arc is left out while the rest resolves, a common-mode direction (only differences determined)
// fixes combinations but resolves no arc, and a float halfway between integers fails the ratio.
#include <gss/graph/gssm_partial_ar.h>

#include <gtest/gtest.h>

#include <random>

#include <Eigen/Cholesky>

using gss::graph::PartialAmbiguityResolver;
using gss::graph::PartialFixOptions;

namespace {

/** A random SPD matrix with correlations: B B^T scaled to diagonal ~ var, plus var/10 I. */
Eigen::MatrixXd correlatedCovariance(int n, double var, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = g(rng);
  Eigen::MatrixXd Q = B * B.transpose() / double(n) * var;
  Q.diagonal().array() += var / 10.0;
  return Q;
}

/** A float vector drawn from N(integers, Q). */
Eigen::VectorXd drawFloat(const Eigen::VectorXd& integers, const Eigen::MatrixXd& Q, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd e(integers.size());
  for (int i = 0; i < e.size(); ++i) e(i) = g(rng);
  return integers + Eigen::MatrixXd(Q.llt().matrixL()) * e;
}

}  // namespace

TEST(GssmPartialAr, StrongSetResolvesEveryArcToItsInteger) {
  std::mt19937 rng(7);
  const int n = 10;
  Eigen::VectorXd truth(n);
  for (int i = 0; i < n; ++i) truth(i) = double(i * 7 - 30);
  const Eigen::MatrixXd Q = correlatedCovariance(n, 1e-3, rng);
  PartialAmbiguityResolver par{PartialFixOptions{}};
  const auto fix = par.resolve(drawFloat(truth, Q, rng), Q);
  ASSERT_TRUE(fix.ok);
  EXPECT_EQ(fix.combinations, n);
  ASSERT_EQ(fix.resolved.size(), std::size_t(n));
  for (std::size_t k = 0; k < fix.resolved.size(); ++k) EXPECT_EQ(fix.integers[k], truth(fix.resolved[k]));
  EXPECT_GE(fix.successRate, 0.999);
  EXPECT_GE(fix.ratio, 3.0);
}

TEST(GssmPartialAr, WeakArcIsLeftOutAndTheRestResolves) {
  std::mt19937 rng(11);
  const int n = 8;
  Eigen::VectorXd truth = Eigen::VectorXd::LinSpaced(n, -3, 4);
  Eigen::MatrixXd Q = correlatedCovariance(n, 1e-3, rng);
  const int weak = 3;  // a satellite that just rose: its arc is barely determined
  Q.row(weak).setZero();
  Q.col(weak).setZero();
  Q(weak, weak) = 4.0;
  Eigen::VectorXd a = drawFloat(truth, Q, rng);
  a(weak) = truth(weak) + 0.45;
  PartialAmbiguityResolver par{PartialFixOptions{}};
  const auto fix = par.resolve(a, Q);
  ASSERT_TRUE(fix.ok);
  EXPECT_EQ(fix.combinations, n - 1);
  ASSERT_EQ(fix.resolved.size(), std::size_t(n - 1));
  for (std::size_t k = 0; k < fix.resolved.size(); ++k) {
    EXPECT_NE(fix.resolved[k], weak);
    EXPECT_EQ(fix.integers[k], truth(fix.resolved[k]));
  }
}

TEST(GssmPartialAr, CommonModeFixesCombinationsButNoArc) {
  // SD-like ambiguities: every difference is precise, their common value is not (variance 2).
  std::mt19937 rng(3);
  const int n = 6;
  const Eigen::VectorXd truth = Eigen::VectorXd::LinSpaced(n, 10, 15);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Constant(n, n, 2.0);
  Q.diagonal().array() += 1e-3;
  PartialAmbiguityResolver par{PartialFixOptions{}};
  const auto fix = par.resolve(drawFloat(truth, Q, rng), Q);
  ASSERT_TRUE(fix.ok);
  EXPECT_EQ(fix.combinations, n - 1);
  EXPECT_TRUE(fix.resolved.empty());
  // The fixed combinations that are differences of two arcs come back as pairs with the true
  // integer difference (the GSSM ties those arcs together).
  ASSERT_FALSE(fix.pairs.empty());
  for (const auto& p : fix.pairs) {
    EXPECT_NE(p.first, p.second);
    EXPECT_EQ(p.integer, truth(p.first) - truth(p.second)) << p.first << " - " << p.second;
  }
}

TEST(GssmPartialAr, ResolvedArcsAreNotReportedAsPairs) {
  std::mt19937 rng(5);
  const int n = 8;
  const Eigen::VectorXd truth = Eigen::VectorXd::LinSpaced(n, -20, 15);
  const Eigen::MatrixXd Q = correlatedCovariance(n, 1e-3, rng);
  PartialAmbiguityResolver par{PartialFixOptions{}};
  const auto fix = par.resolve(drawFloat(truth, Q, rng), Q);
  ASSERT_TRUE(fix.ok);
  ASSERT_EQ(fix.resolved.size(), std::size_t(n));
  EXPECT_TRUE(fix.pairs.empty());
}

TEST(GssmPartialAr, FloatHalfwayBetweenIntegersFailsTheRatio) {
  const int n = 5;
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n) * 1e-3;
  Eigen::VectorXd a = Eigen::VectorXd::Constant(n, 2.0);
  a(0) = 2.5;  // equally far from 2 and 3: no subset containing it validates; the rest do
  PartialAmbiguityResolver par{PartialFixOptions{}};
  const auto fix = par.resolve(a, Q);
  ASSERT_TRUE(fix.ok);
  for (int i : fix.resolved) EXPECT_NE(i, 0);
  a.setConstant(2.5);
  EXPECT_FALSE(par.resolve(a, Q).ok);
}

TEST(GssmPartialAr, VarianceScaleRefusesAMarginalSet) {
  // sigma 0.1 cycle, independent: success rate erf(1 / (2 sqrt(2 * 0.01)))^6 ~ 1 - 3e-6 as given, but
  // erf(1 / (2 sqrt(2 * 0.09)))^6 ~ 0.55 with Q taken as 9x optimistic.
  const int n = 6;
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n) * 0.01;
  Eigen::VectorXd a(n);
  a << 1.02, -3.01, 4.03, 0.0, 7.01, -2.02;
  PartialFixOptions o;
  PartialAmbiguityResolver asGiven{o};
  EXPECT_TRUE(asGiven.resolve(a, Q).ok);
  o.minVarianceScale = 9.0;
  PartialAmbiguityResolver inflated{o};
  EXPECT_FALSE(inflated.resolve(a, Q).ok);
}
