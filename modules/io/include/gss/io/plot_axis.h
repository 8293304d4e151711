#pragma once
/** @file plot_axis.h
 *  Axis arithmetic of the figures of `gssrtk plot` (MRPT-free, so it is unit-tested without the
 *  plot library): "nice" tick steps (1, 2 or 5 times a power of ten), clock-time ticks, tick label
 *  text, the affine data-to-pixel map and equal metres-per-pixel ranges for maps. */
#include <optional>
#include <string>
#include <vector>

namespace gss::io::plot {

/** A closed data interval [lo, hi]. */
struct Interval {
  double lo = 0.0, hi = 1.0;
  double span() const { return hi - lo; }
};

/** Tick positions of one axis and how to print them. */
struct Ticks {
  std::vector<double> values;  ///< increasing, inside the range
  double step = 0.0;
  int decimals = 0;            ///< digits after the decimal point that keep neighbouring labels distinct
};

/** The smallest step of the form {1, 2, 5} x 10^k that cuts `span` into at most `maxIntervals`
 *  intervals: step >= span / maxIntervals. span <= 0 or not finite gives 1. */
double niceStep(double span, int maxIntervals);

/** Ticks k * niceStep(range.span(), maxIntervals) inside `range` (1e-9 step tolerance at the ends). */
Ticks niceTicks(Interval range, int maxIntervals);

/** `data` widened to whole multiples of its nice step, so the frame starts and ends on a tick. A
 *  degenerate range (lo == hi) first becomes lo +- max(1, |lo| / 10). */
Interval niceRange(Interval data, int maxIntervals);

/** Ticks for a time-of-day axis [s]: steps among 1, 2, 5, 10, 15, 30 s, 1, 2, 5, 10, 15, 30 min,
 *  1, 2, 3, 6, 12, 24 h (the smallest with at most `maxIntervals` intervals), at multiples of the step. */
Ticks clockTicks(Interval range_s, int maxIntervals);

/** `value` with `decimals` digits; never prints "-0". */
std::string formatTick(double value, int decimals);
/** Seconds of day as "hh:mm" when `step_s` is a whole number of minutes, else "hh:mm:ss"
 *  (hours wrap at 24). */
std::string formatClock(double seconds, double step_s);

/** Affine map from data to pixels, p = p0 + (v - d0) (p1 - p0) / (d1 - d0). Image rows grow
 *  downwards, so a vertical axis is built with p0 = bottom row, p1 = top row. */
class LinearMap {
 public:
  LinearMap(Interval data, double p0_px, double p1_px);
  double toPixel(double value) const { return p0_ + (value - d0_) * scale_; }
  double toData(double pixel) const { return d0_ + (pixel - p0_) / scale_; }
  double pixelsPerUnit() const { return scale_; }

 private:
  double d0_, p0_, scale_;
};

/** Widens one of `x` and `y` about its centre so that a data unit spans the same number of pixels
 *  on both axes of a `width_px` x `height_px` plot area (a map drawn to scale). */
void equalScale(Interval& x, Interval& y, double width_px, double height_px);

/** Smallest interval holding every finite value; nullopt when none is finite. */
std::optional<Interval> finiteRange(const std::vector<double>& values);

}  // namespace gss::io::plot
