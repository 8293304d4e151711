// Long-run variance factors of time-correlated residuals (correlatedVarianceFactors, gssm_solver.h;
// OutputCorrelation, gssm_window.h): the output covariance of a position that the graph averaged
// over correlated epochs as if they were independent is scaled by them (GssmOptions::correlationTime_s).
#include <gss/graph/gssm_solver.h>
#include <gss/graph/gssm_window.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using gss::graph::correlatedVarianceFactors;
using gss::graph::WhitenedSeries;

namespace {

/** `arcs` series over `n` positions, unit-variance AR(1) with lag-1 correlation rho. */
WhitenedSeries ar1Series(int arcs, uint32_t n, double rho, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  WhitenedSeries s;
  for (int a = 0; a < arcs; ++a) {
    double x = g(rng);
    for (uint32_t p = 0; p < n; ++p) {
      s.position.push_back(p);
      s.w.push_back(x);
      x = rho * x + std::sqrt(1.0 - rho * rho) * g(rng);
    }
    s.start.push_back(s.position.size());
  }
  return s;
}

std::vector<double> times(uint32_t n, double dt_s) {
  std::vector<double> t(n);
  for (uint32_t p = 0; p < n; ++p) t[p] = p * dt_s;
  return t;
}

}  // namespace

TEST(GssmCorrelation, CorrelatedResidualsAt10HzInflateByTheirLongRunFactor) {
  // rho = 0.9 per 0.1 s; pairs below 1 s: lags 1..9, F = 1 + 2 sum_k rho^k = 11.25.
  const uint32_t n = 6000;
  const WhitenedSeries s = ar1Series(6, n, 0.9, 1);
  const std::vector<double> f = correlatedVarianceFactors(s, times(n, 0.1), 1.0, 30.0);
  const double expected = 1.0 + 2.0 * 0.9 * (1.0 - std::pow(0.9, 9)) / 0.1;
  double mean = 0;
  for (uint32_t p = 500; p < n - 500; ++p) mean += f[p] / double(n - 1000);
  EXPECT_NEAR(mean, expected, 0.15 * expected);
  EXPECT_GT(f[n / 2], 5.0);
}

TEST(GssmCorrelation, WhiteResidualsKeepTheirCovariance) {
  const uint32_t n = 6000;
  const WhitenedSeries s = ar1Series(6, n, 0.0, 2);
  const std::vector<double> f = correlatedVarianceFactors(s, times(n, 0.1), 1.0, 30.0);
  for (uint32_t p = 0; p < n; ++p) {
    EXPECT_GE(f[p], 1.0);
    EXPECT_LT(f[p], 1.6) << p;
  }
}

TEST(GssmCorrelation, OneHertzSessionsAndOffAreUnchanged) {
  // At 1 Hz no two residuals are closer than 1 s: no pair, every factor exactly 1 (the 1 Hz
  // sessions' .pos files are byte-identical), however correlated; the same with the key at 0.
  const uint32_t n = 600;
  const WhitenedSeries s = ar1Series(6, n, 0.9, 3);
  for (double tc : {1.0, 0.0})
    for (double v : correlatedVarianceFactors(s, times(n, tc == 0.0 ? 0.1 : 1.0), tc, 5.0)) EXPECT_EQ(v, 1.0);
  // Solution times (tag - receiver clock) jitter: severe seed 1 at 1 Hz has steps of 0.999994 s.
  std::vector<double> jittered = times(n, 1.0);
  for (uint32_t p = 1; p < n; p += 2) jittered[p] -= 6e-6;
  for (double v : correlatedVarianceFactors(s, jittered, 1.0, 5.0)) EXPECT_EQ(v, 1.0);
  // Pairs 1 s apart count from a correlation time above 1 s.
  const std::vector<double> f = correlatedVarianceFactors(s, times(n, 1.0), 2.0, 30.0);
  EXPECT_GT(f[n / 2], 1.5);
}

TEST(GssmCorrelation, WindowOutputPoolsTheEpochsLeftInTheHalfWindowBeforeIt) {
  // OutputCorrelation (gssm_window.h): an epoch's factor pools its own sums with those of the
  // epochs that left in the half window before it, never with later ones.
  gss::graph::OutputCorrelation c(5.0);
  const gss::gnss::GpsTime t0 = gss::gnss::GpsTime::fromWeekTow(2300, 3600.0);
  const gss::graph::CorrelationSums correlated{20.0, 2.0, 4.0}, white{2.0, 2.0, 4.0}, noPair{2.0, 2.0, 0.0};
  EXPECT_EQ(c.leave(t0, correlated), 1.0);  // 2 residuals: too few
  EXPECT_EQ(c.leave(t0 + 1.0, white), 22.0 / 4.0);  // with the first epoch's
  EXPECT_EQ(c.leave(t0 + 2.0, white), 24.0 / 6.0);
  EXPECT_EQ(c.leave(t0 + 5.5, white), 6.0 / 6.0);  // the first epoch is > 5 s before
  gss::graph::OutputCorrelation oneHertz(5.0);  // no pair: exactly 1
  for (int k = 0; k < 10; ++k) EXPECT_EQ(oneHertz.leave(t0 + k, noPair), 1.0);
}
