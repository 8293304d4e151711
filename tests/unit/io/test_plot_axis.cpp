// Axis arithmetic of the figures: 1-2-5 tick steps (hand-picked cases and the defining
// properties over many spans), tick positions, frames on ticks, clock ticks and labels, the
// data-to-pixel map and equal-scale ranges.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "gss/io/plot_axis.h"

namespace {

using namespace gss::io::plot;

/** Mantissa of a positive number: step / 10^floor(log10 step), in [1, 10). */
double mantissa(double v) { return v / std::pow(10.0, std::floor(std::log10(v) + 1e-12)); }

TEST(PlotAxis, NiceStepHandPickedCases) {
  EXPECT_DOUBLE_EQ(niceStep(10.0, 5), 2.0);
  EXPECT_DOUBLE_EQ(niceStep(1.0, 5), 0.2);
  EXPECT_DOUBLE_EQ(niceStep(13.0, 5), 5.0);     // 2.6 -> 5
  EXPECT_DOUBLE_EQ(niceStep(100.0, 10), 10.0);  // exactly 10 intervals of 10
  EXPECT_DOUBLE_EQ(niceStep(7.3, 3), 5.0);
  EXPECT_NEAR(niceStep(0.003, 3), 0.001, 1e-15);
  EXPECT_DOUBLE_EQ(niceStep(4.2e6, 4), 2e6);
  EXPECT_DOUBLE_EQ(niceStep(0.0, 5), 1.0);  // degenerate input: a usable step, never 0 or NaN
  EXPECT_DOUBLE_EQ(niceStep(-3.0, 5), 1.0);
  EXPECT_DOUBLE_EQ(niceStep(std::numeric_limits<double>::quiet_NaN(), 5), 1.0);
}

TEST(PlotAxis, NiceStepIsTheSmallest125StepThatFits) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-6.0, 7.0);
  for (int i = 0; i < 2000; ++i) {
    const double span = std::pow(10.0, exponent(rng));
    const int n = 2 + i % 9;
    const double step = niceStep(span, n);
    const double m = mantissa(step);
    EXPECT_TRUE(std::fabs(m - 1) < 1e-9 || std::fabs(m - 2) < 1e-9 || std::fabs(m - 5) < 1e-9) << step;
    EXPECT_LE(span / step, n * (1 + 1e-9)) << span << " " << n;
    // The next smaller 1-2-5 number would need more than n intervals.
    const double smaller = std::fabs(m - 1) < 1e-9 ? step / 2 : std::fabs(m - 2) < 1e-9 ? step / 2 : step * 2 / 5;
    EXPECT_GT(span / smaller, n * (1 - 1e-9)) << span << " " << n;
  }
}

TEST(PlotAxis, TicksAreStepMultiplesInsideTheRange) {
  const Ticks t = niceTicks({-0.05, 0.15}, 4);
  ASSERT_EQ(t.values.size(), 5u);
  EXPECT_DOUBLE_EQ(t.step, 0.05);
  EXPECT_EQ(t.decimals, 2);
  for (std::size_t i = 0; i < t.values.size(); ++i) EXPECT_NEAR(t.values[i], -0.05 + 0.05 * double(i), 1e-12);
  EXPECT_EQ(t.values[1], 0.0);
  EXPECT_FALSE(std::signbit(t.values[1]));  // a true zero, printed "0.00" not "-0.00"

  const Ticks u = niceTicks({0.0, 0.1 + 0.2}, 3);  // 0.30000000000000004: still ends on the 0.3 tick
  ASSERT_EQ(u.values.size(), 4u);
  EXPECT_NEAR(u.values.back(), 0.3, 1e-12);
  EXPECT_EQ(niceTicks({3, 97}, 5).values, (std::vector<double>{20, 40, 60, 80}));
  EXPECT_EQ(niceTicks({0, 10}, 5).decimals, 0);
}

TEST(PlotAxis, NiceRangeStartsAndEndsOnTicks) {
  const Interval r = niceRange({0.013, 0.87}, 5);
  EXPECT_DOUBLE_EQ(r.lo, 0.0);
  EXPECT_DOUBLE_EQ(r.hi, 1.0);
  const Interval flat = niceRange({5.0, 5.0}, 5);  // a constant: +-1 around it
  EXPECT_LE(flat.lo, 4.0);
  EXPECT_GE(flat.hi, 6.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> v(-1000.0, 1000.0);
  for (int i = 0; i < 500; ++i) {
    double a = v(rng), b = v(rng) * std::pow(10.0, -double(i % 6));
    if (a > b) std::swap(a, b);
    const int n = 3 + i % 6;
    const Interval nr = niceRange({a, b}, n);
    EXPECT_LE(nr.lo, a);
    EXPECT_GE(nr.hi, b);
    const Ticks t = niceTicks(nr, n);
    ASSERT_FALSE(t.values.empty());
    EXPECT_NEAR(t.values.front(), nr.lo, 1e-9 * t.step) << a << " " << b << " " << n;
    EXPECT_NEAR(t.values.back(), nr.hi, 1e-9 * t.step) << a << " " << b << " " << n;
  }
}

TEST(PlotAxis, ClockTicksAndLabels) {
  const Ticks t = clockTicks({23400.0, 23760.0}, 6);  // 06:30-06:36, at most 6 intervals
  EXPECT_DOUBLE_EQ(t.step, 60.0);
  ASSERT_EQ(t.values.size(), 7u);
  EXPECT_DOUBLE_EQ(t.values.front(), 23400.0);
  EXPECT_EQ(formatClock(t.values.front(), t.step), "06:30");
  EXPECT_DOUBLE_EQ(clockTicks({0, 100}, 5).step, 30.0);  // 20 s raw -> 30 s
  EXPECT_DOUBLE_EQ(clockTicks({0, 7 * 3600.0}, 4).step, 7200.0);
  EXPECT_DOUBLE_EQ(clockTicks({0, 10 * 86400.0}, 4).step, 3 * 86400.0);  // whole days beyond 24 h
  EXPECT_EQ(formatClock(23415.0, 15.0), "06:30:15");
  EXPECT_EQ(formatClock(86400.0 + 3600.0, 60.0), "01:00");  // wraps at midnight
  EXPECT_EQ(formatClock(-60.0, 60.0), "23:59");
}

TEST(PlotAxis, TickText) {
  EXPECT_EQ(formatTick(-0.0001, 2), "0.00");
  EXPECT_EQ(formatTick(-1.5, 1), "-1.5");
  EXPECT_EQ(formatTick(20.0, 0), "20");
  EXPECT_EQ(formatTick(0.05, 2), "0.05");
}

TEST(PlotAxis, LinearMapSendsDataToPixelsAndBack) {
  const LinearMap x({0.0, 10.0}, 100.0, 600.0);
  EXPECT_DOUBLE_EQ(x.toPixel(0.0), 100.0);
  EXPECT_DOUBLE_EQ(x.toPixel(10.0), 600.0);
  EXPECT_DOUBLE_EQ(x.toPixel(5.0), 350.0);
  EXPECT_DOUBLE_EQ(x.toPixel(-2.0), 0.0);  // outside: extrapolated (the canvas clips)
  EXPECT_DOUBLE_EQ(x.pixelsPerUnit(), 50.0);
  const LinearMap y({-1.0, 1.0}, 500.0, 100.0);  // image rows grow downwards
  EXPECT_DOUBLE_EQ(y.toPixel(1.0), 100.0);
  EXPECT_DOUBLE_EQ(y.toPixel(-1.0), 500.0);
  EXPECT_DOUBLE_EQ(y.toPixel(0.0), 300.0);
  for (double v : {-0.7, 0.0, 0.33, 2.5}) EXPECT_NEAR(y.toData(y.toPixel(v)), v, 1e-12);
  const LinearMap flat({3.0, 3.0}, 0.0, 10.0);  // no division by zero
  EXPECT_TRUE(std::isfinite(flat.toPixel(4.0)));
}

TEST(PlotAxis, EqualScaleWidensTheShorterAxisAboutItsCentre) {
  Interval x{0, 100}, y{0, 10};
  equalScale(x, y, 1000, 500);  // 0.1 m/px on x, 0.02 m/px on y: y grows to 50 m
  EXPECT_DOUBLE_EQ(x.lo, 0.0);
  EXPECT_DOUBLE_EQ(x.hi, 100.0);
  EXPECT_DOUBLE_EQ(y.lo, -20.0);
  EXPECT_DOUBLE_EQ(y.hi, 30.0);
  Interval a{-5, 5}, b{0, 400};
  equalScale(a, b, 800, 400);
  EXPECT_DOUBLE_EQ(b.span(), 400.0);
  EXPECT_DOUBLE_EQ(a.span(), 800.0);
  EXPECT_DOUBLE_EQ(0.5 * (a.lo + a.hi), 0.0);
  const LinearMap mx(a, 0, 800), my(b, 400, 0);
  EXPECT_DOUBLE_EQ(mx.pixelsPerUnit(), -my.pixelsPerUnit());  // one metre, same length both ways
}

TEST(PlotAxis, FiniteRangeIgnoresNaNAndInfinity) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto r = finiteRange({nan, 3.0, -inf, -2.0, 7.5, nan});
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->lo, -2.0);
  EXPECT_DOUBLE_EQ(r->hi, 7.5);
  EXPECT_FALSE(finiteRange({nan, inf}));
  EXPECT_FALSE(finiteRange({}));
}

}  // namespace
