#include "gss/io/plot_axis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace gss::io::plot {

namespace {
constexpr double kTickTolerance = 1e-9;  // of a step: 0.1 + 0.2 must still land on the 0.3 tick

std::vector<double> multiplesInside(Interval r, double step) {
  std::vector<double> v;
  const double first = std::ceil(r.lo / step - kTickTolerance);
  const double last = std::floor(r.hi / step + kTickTolerance);
  for (double k = first; k <= last && v.size() < 1000; k += 1.0) v.push_back(k * step == 0.0 ? 0.0 : k * step);
  return v;
}
}  // namespace

double niceStep(double span, int maxIntervals) {
  if (!(span > 0.0) || !std::isfinite(span) || maxIntervals < 1) return 1.0;
  const double raw = span / maxIntervals;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * decade >= raw * (1.0 - 1e-12)) return m * decade;
  return 10.0 * decade;
}

Ticks niceTicks(Interval range, int maxIntervals) {
  Ticks t;
  t.step = niceStep(range.span(), maxIntervals);
  t.values = multiplesInside(range, t.step);
  t.decimals = std::max(0, int(-std::floor(std::log10(t.step) + kTickTolerance)));
  return t;
}

Interval niceRange(Interval data, int maxIntervals) {
  if (!(data.hi > data.lo)) {
    const double half = std::max(1.0, std::fabs(data.lo) / 10.0);
    data = {data.lo - half, data.lo + half};
  }
  // Widening can raise the step; repeat until the frame is made of whole steps of its own ticks.
  Interval r = data;
  for (int i = 0; i < 4; ++i) {
    const double step = niceStep(r.span(), maxIntervals);
    const Interval next{std::floor(data.lo / step + kTickTolerance) * step, std::ceil(data.hi / step - kTickTolerance) * step};
    if (next.lo == r.lo && next.hi == r.hi) break;
    r = next;
  }
  return r;
}

Ticks clockTicks(Interval range_s, int maxIntervals) {
  static constexpr std::array<double, 18> kSteps_s = {1,   2,   5,    10,   15,   30,    60,    120,   300,
                                                      600, 900, 1800, 3600, 7200, 10800, 21600, 43200, 86400};
  Ticks t;
  const double raw = maxIntervals >= 1 && range_s.span() > 0 ? range_s.span() / maxIntervals : 1.0;
  t.step = kSteps_s.back();
  for (double s : kSteps_s)
    if (s >= raw * (1.0 - 1e-12)) {
      t.step = s;
      break;
    }
  if (raw > kSteps_s.back()) t.step = std::ceil(raw / 86400.0) * 86400.0;  // whole days
  t.values = multiplesInside(range_s, t.step);
  return t;
}

std::string formatTick(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 12), value);
  std::string s = buf;
  // "-0.00": every digit zero -> drop the sign
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string formatClock(double seconds, double step_s) {
  double s = std::fmod(std::round(seconds), 86400.0);
  if (s < 0) s += 86400.0;
  const long total = long(s);
  char buf[32];
  const bool wholeMinutes = std::fmod(step_s, 60.0) == 0.0;
  if (wholeMinutes) std::snprintf(buf, sizeof buf, "%02ld:%02ld", total / 3600, (total / 60) % 60);
  else std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", total / 3600, (total / 60) % 60, total % 60);
  return buf;
}

LinearMap::LinearMap(Interval data, double p0_px, double p1_px)
    : d0_(data.lo), p0_(p0_px), scale_((p1_px - p0_px) / (data.span() != 0.0 ? data.span() : 1.0)) {}

void equalScale(Interval& x, Interval& y, double width_px, double height_px) {
  if (!(width_px > 0) || !(height_px > 0)) return;
  const double xPerPx = x.span() / width_px, yPerPx = y.span() / height_px;
  Interval& widen = xPerPx > yPerPx ? y : x;
  const double perPx = std::max(xPerPx, yPerPx);
  const double half = 0.5 * perPx * (xPerPx > yPerPx ? height_px : width_px);
  const double centre = 0.5 * (widen.lo + widen.hi);
  widen = {centre - half, centre + half};
}

std::optional<Interval> finiteRange(const std::vector<double>& values) {
  std::optional<Interval> r;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (!r) r = Interval{v, v};
    else r = Interval{std::min(r->lo, v), std::max(r->hi, v)};
  }
  return r;
}

}  // namespace gss::io::plot
