#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <random>

#include "gss/rtk/lambda.h"

using gss::rtk::IntegerSolution;
using gss::rtk::LambdaSolver;

namespace {
double quadForm(const Eigen::VectorXd& d, const Eigen::MatrixXd& Qinv) { return d.dot(Qinv * d); }

/** Exhaustive integer least squares over a box around the rounded float (small n only). */
void bruteForce(const Eigen::VectorXd& a, const Eigen::MatrixXd& Q, int radius, Eigen::VectorXd& best, double& s1,
                Eigen::VectorXd& second, double& s2) {
  const int n = int(a.size());
  const Eigen::MatrixXd Qinv = Q.inverse();
  s1 = s2 = 1e300;
  Eigen::VectorXd z(n);
  std::vector<int> off(n, -radius);
  for (;;) {
    for (int i = 0; i < n; ++i) z(i) = std::round(a(i)) + off[i];
    const double s = quadForm(a - z, Qinv);
    if (s < s1) {
      second = best; s2 = s1; best = z; s1 = s;
    } else if (s < s2) {
      second = z; s2 = s;
    }
    int i = 0;
    while (i < n && ++off[i] > radius) off[i++] = -radius;
    if (i == n) break;
  }
}

Eigen::MatrixXd randomCovariance(int n, std::mt19937& rng, double scale, double correlation) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = g(rng);
  // Strongly correlated, like DD ambiguities after a short observation span.
  Eigen::MatrixXd Q = scale * (A * A.transpose() / n + (1.0 - correlation) * Eigen::MatrixXd::Identity(n, n));
  Eigen::VectorXd common = Eigen::VectorXd::Ones(n);
  Q += scale * correlation * 5.0 * common * common.transpose();
  return Q;
}
}  // namespace

TEST(Lambda, LtDLReconstructsQ) {
  std::mt19937 rng(1);
  for (int n = 1; n <= 8; ++n) {
    const Eigen::MatrixXd Q = randomCovariance(n, rng, 0.3, 0.9);
    Eigen::MatrixXd L;
    Eigen::VectorXd D;
    ASSERT_TRUE(LambdaSolver::factorLtDL(Q, L, D));
    EXPECT_TRUE(L.diagonal().isOnes(1e-12));
    EXPECT_TRUE(L.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));
    EXPECT_LT((L.transpose() * D.asDiagonal() * L - Q).norm(), 1e-10 * Q.norm());
  }
  Eigen::MatrixXd notPd = Eigen::MatrixXd::Identity(2, 2);
  notPd(1, 1) = -1.0;
  Eigen::MatrixXd L;
  Eigen::VectorXd D;
  EXPECT_FALSE(LambdaSolver::factorLtDL(notPd, L, D));
}

TEST(Lambda, ReductionIsUnimodularAndDecorrelates) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 7;
    const Eigen::MatrixXd Q = randomCovariance(n, rng, 0.5, 0.95);
    Eigen::MatrixXd L, Z;
    Eigen::VectorXd D;
    ASSERT_TRUE(LambdaSolver::factorLtDL(Q, L, D));
    LambdaSolver::reduce(L, D, Z);
    EXPECT_NEAR(std::fabs(Z.determinant()), 1.0, 1e-9);
    EXPECT_TRUE((Z.array() - Z.array().round()).abs().maxCoeff() == 0.0);
    const Eigen::MatrixXd Qz = Z.transpose() * Q * Z;
    EXPECT_LT((L.transpose() * D.asDiagonal() * L - Qz).norm(), 1e-8 * Qz.norm());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < i; ++j) EXPECT_LE(std::fabs(L(i, j)), 0.5 + 1e-12);
    // Decorrelation: the product of conditional variances (det Q) is invariant, the diagonal shrinks.
    EXPECT_LE(Qz.diagonal().prod(), Q.diagonal().prod() * (1.0 + 1e-9));
  }
}

TEST(Lambda, ClassicThreeDimensionalExample) {
  // de Jonge & Tiberius (1996) / Teunissen's textbook example: strongly correlated 3-D problem.
  Eigen::MatrixXd Q(3, 3);
  Q << 6.290, 5.978, 0.544, 5.978, 6.292, 2.340, 0.544, 2.340, 6.288;
  Eigen::VectorXd a(3);
  a << 5.45, 3.10, 2.97;
  LambdaSolver solver;
  const IntegerSolution sol = solver.solve(a, Q);
  ASSERT_TRUE(sol.ok);
  Eigen::VectorXd best, second;
  double s1, s2;
  bruteForce(a, Q, 6, best, s1, second, s2);
  EXPECT_EQ(sol.best, best);
  EXPECT_EQ(sol.secondBest, second);
  EXPECT_NEAR(sol.bestSquaredNorm, s1, 1e-9);
  EXPECT_NEAR(sol.secondSquaredNorm, s2, 1e-9);
  Eigen::VectorXd expected(3);
  expected << 5, 3, 4;
  EXPECT_EQ(sol.best, expected);
}

TEST(Lambda, MatchesBruteForceOnRandomProblems) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  LambdaSolver solver;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + trial % 4;
    const Eigen::MatrixXd Q = randomCovariance(n, rng, 0.05 + 0.3 * (trial % 5), 0.9);
    Eigen::VectorXd a(n);
    for (int i = 0; i < n; ++i) a(i) = u(rng);
    const IntegerSolution sol = solver.solve(a, Q);
    ASSERT_TRUE(sol.ok);
    Eigen::VectorXd best, second;
    double s1, s2;
    bruteForce(a, Q, n <= 2 ? 12 : 5, best, s1, second, s2);
    EXPECT_NEAR(sol.bestSquaredNorm, s1, 1e-7 * (1 + s1)) << "trial " << trial;
    EXPECT_NEAR(sol.secondSquaredNorm, s2, 1e-7 * (1 + s2)) << "trial " << trial;
    EXPECT_EQ(sol.best, best) << "trial " << trial;
    EXPECT_GE(sol.ratio(), 1.0);
  }
}

TEST(Lambda, RecoversTrueIntegersFromPreciseFloats) {
  // Float = true integers + noise drawn from Q: with small Q the fix must be the truth, the ratio
  // large and the bootstrapped success rate close to 1.
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0.0, 1.0);
  LambdaSolver solver;
  const int n = 12;
  const Eigen::MatrixXd Q = randomCovariance(n, rng, 0.002, 0.95);
  const Eigen::MatrixXd C = Q.llt().matrixL();
  Eigen::VectorXd truth(n), noise(n);
  for (int i = 0; i < n; ++i) {
    truth(i) = std::round(1e6 * g(rng));
  }
  for (int i = 0; i < n; ++i) noise(i) = g(rng);
  const Eigen::VectorXd a = truth + C * noise;
  const IntegerSolution sol = solver.solve(a, Q);
  ASSERT_TRUE(sol.ok);
  EXPECT_EQ(sol.best, truth);
  EXPECT_GT(sol.ratio(), 3.0);
  EXPECT_GT(sol.bootstrapSuccessRate, 0.99);
}

TEST(Lambda, RejectsInvalidInput) {
  LambdaSolver solver;
  Eigen::VectorXd a(2);
  a << 1.2, std::nan("");
  EXPECT_FALSE(solver.solve(a, Eigen::MatrixXd::Identity(2, 2)).ok);
  a << 1.2, 3.4;
  EXPECT_FALSE(solver.solve(a, Eigen::MatrixXd::Identity(3, 3)).ok);
  EXPECT_FALSE(solver.solve(a, -Eigen::MatrixXd::Identity(2, 2)).ok);
}
