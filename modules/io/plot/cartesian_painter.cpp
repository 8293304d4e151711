#include <algorithm>
#include <cmath>

#include "panel_painters.h"

namespace gss::io::plot {

namespace {

constexpr double kXTickSpacing_px = 110.0;     // a number label and some air
constexpr double kClockTickSpacing_px = 130.0;  // "hh:mm:ss"
constexpr double kYTickSpacing_px = 45.0;

int tickIntervals(double length_px, double spacing_px) { return std::clamp(int(length_px / spacing_px), 2, 10); }

std::optional<Interval> unite(std::optional<Interval> a, std::optional<Interval> b) {
  if (!a) return b;
  if (!b) return a;
  return Interval{std::min(a->lo, b->lo), std::max(a->hi, b->hi)};
}

std::optional<Interval> dataYRange(const Panel& p) {
  std::optional<Interval> r;
  for (const Series& s : p.series) r = unite(r, finiteRange(s.y));
  return r;
}

/** Both ranges of a map drawn to scale: the data plus 5 % (at least 1 unit) on each side, then
 *  widened so that a unit has the same length on both axes. */
void equalScaleRanges(const Panel& p, const PixelRect& area, Interval& x, Interval& y) {
  const Interval dx = dataXRange(p).value_or(Interval{-1, 1}), dy = dataYRange(p).value_or(Interval{-1, 1});
  const double pad = std::max(1.0, 0.05 * std::max(dx.span(), dy.span()));
  x = {dx.lo - pad, dx.hi + pad};
  y = {dy.lo - pad, dy.hi + pad};
  equalScale(x, y, area.width, area.height);
}

}  // namespace

void drawSeries(Canvas& canvas, const Series& s, const ToPixel& toPixel) {
  const std::size_t n = std::min(s.x.size(), s.y.size());
  bool havePrev = false;
  double px0 = 0, py0 = 0;
  for (std::size_t i = 0; s.line && i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
      havePrev = false;
      continue;
    }
    double px = 0, py = 0;
    toPixel(s.x[i], s.y[i], px, py);
    if (havePrev) canvas.line(px0, py0, px, py, s.colour, s.lineWidth_px);
    const bool nextBreaks = i + 1 >= n || !std::isfinite(s.x[i + 1]) || !std::isfinite(s.y[i + 1]);
    if (!havePrev && nextBreaks) canvas.dot(px, py, std::max(1.5, s.lineWidth_px), s.colour);  // a point alone
    px0 = px, py0 = py, havePrev = true;
  }
  if (s.dotRadius_px <= 0) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
    double px = 0, py = 0;
    toPixel(s.x[i], s.y[i], px, py);
    canvas.dot(px, py, s.dotRadius_px, s.colour);
  }
}

std::optional<Interval> dataXRange(const Panel& p) {
  std::optional<Interval> r;
  for (const Series& s : p.series) r = unite(r, finiteRange(s.x));
  for (const Band& b : p.bands) r = unite(r, finiteRange({b.x0, b.x1}));
  return r;
}

Interval finishXRange(const Axis& axis, std::optional<Interval> data) {
  if (axis.range) return *axis.range;
  if (axis.kind == AxisKind::ClockTime) {
    Interval r = data.value_or(Interval{0, 60});
    if (r.span() < 60.0) r = {0.5 * (r.lo + r.hi) - 30.0, 0.5 * (r.lo + r.hi) + 30.0};
    return r;
  }
  return niceRange(data.value_or(Interval{0, 1}), 8);
}

CartesianPainter::CartesianPainter(const Panel& panel, const PixelRect& area, Interval xRange, bool xTickLabels)
    : panel_(panel), area_(area), x_(xRange), xTickLabels_(xTickLabels) {
  const int yIntervals = tickIntervals(area.height, kYTickSpacing_px);
  if (panel.equalScale) {
    equalScaleRanges(panel, area, x_, y_);
  } else {
    Interval data = dataYRange(panel).value_or(Interval{0, 1});
    if (panel.y.includeZero) data = {std::min(data.lo, 0.0), std::max(data.hi, 0.0)};
    y_ = panel.y.range ? *panel.y.range : niceRange(data, yIntervals);
  }
  if (panel.x.kind == AxisKind::ClockTime) xTicks_ = clockTicks(x_, tickIntervals(area.width, kClockTickSpacing_px));
  else xTicks_ = niceTicks(x_, tickIntervals(area.width, kXTickSpacing_px));
  yTicks_ = niceTicks(y_, yIntervals);
  // Counts: fewer intervals until the step is at least the axis' smallest step.
  for (int n = yIntervals - 1; n >= 1 && yTicks_.step < panel.y.minTickStep; --n) yTicks_ = niceTicks(y_, n);
}

std::string CartesianPainter::xTickText(double v) const {
  return panel_.x.kind == AxisKind::ClockTime ? formatClock(v, xTicks_.step) : formatTick(v, xTicks_.decimals);
}

void CartesianPainter::paint(Canvas& canvas) const {
  const LinearMap mx(x_, area_.x, area_.right()), my(y_, area_.bottom(), area_.y);
  canvas.clipTo(area_);
  for (const Band& b : panel_.bands) {
    const double x0 = std::max(mx.toPixel(b.x0), double(area_.x)), x1 = std::min(mx.toPixel(b.x1), double(area_.right()));
    if (x1 > x0) canvas.fillRect({int(std::floor(x0)), area_.y, std::max(1, int(std::ceil(x1 - x0))), area_.height}, b.colour);
  }
  paintGrid(canvas);
  const ToPixel toPixel = [&](double x, double y, double& px, double& py) { px = mx.toPixel(x), py = my.toPixel(y); };
  for (const Series& s : panel_.series) drawSeries(canvas, s, toPixel);
  for (const TextLabel& l : panel_.labels)
    canvas.text(l.text, mx.toPixel(l.x) + 5, my.toPixel(l.y) - 5, TextSize::Small, l.colour, HAlign::Left, VAlign::Bottom, true);
  canvas.clearClip();
  paintAxes(canvas);
}

void CartesianPainter::paintGrid(Canvas& canvas) const {
  if (!panel_.bands.empty() && !panel_.y.showTicks) return;  // a colour strip: no grid over it
  const LinearMap mx(x_, area_.x, area_.right()), my(y_, area_.bottom(), area_.y);
  for (double v : xTicks_.values) canvas.line(mx.toPixel(v), area_.y, mx.toPixel(v), area_.bottom(), style::kGrid, 1);
  if (panel_.y.showTicks)
    for (double v : yTicks_.values) canvas.line(area_.x, my.toPixel(v), area_.right(), my.toPixel(v), style::kGrid, 1);
  if (panel_.y.showTicks && !panel_.equalScale && y_.lo < 0 && y_.hi > 0)
    canvas.line(area_.x, my.toPixel(0), area_.right(), my.toPixel(0), style::kZeroLine, 1);
}

int CartesianPainter::yTickLabelWidth(const Canvas& canvas) const {
  int widest = 0;
  if (panel_.y.showTicks)
    for (double v : yTicks_.values) {
      int w = 0, h = 0;
      canvas.measure(formatTick(v, yTicks_.decimals), TextSize::Small, w, h);
      widest = std::max(widest, w);
    }
  return widest;
}

void CartesianPainter::paintAxes(Canvas& canvas) const {
  const LinearMap mx(x_, area_.x, area_.right()), my(y_, area_.bottom(), area_.y);
  canvas.frameRect(area_, style::kInk);
  for (double v : xTicks_.values) {
    const double px = mx.toPixel(v);
    canvas.line(px, area_.bottom(), px, area_.bottom() + style::kTickLength_px, style::kInk, 1);
    if (xTickLabels_)
      canvas.text(xTickText(v), px, area_.bottom() + style::kTickLength_px + 5, TextSize::Small, style::kTickText,
                  HAlign::Centre, VAlign::Top);
  }
  if (panel_.y.showTicks)
    for (double v : yTicks_.values) {
      const double py = my.toPixel(v);
      canvas.line(area_.x - style::kTickLength_px, py, area_.x, py, style::kInk, 1);
      canvas.text(formatTick(v, yTicks_.decimals), area_.x - style::kTickLength_px - 5, py, TextSize::Small, style::kTickText, HAlign::Right,
                  VAlign::Middle);
    }
  const double labelX = area_.x - style::kTickLength_px - 5 - yTickLabelWidth(canvas) - 18;
  if (panel_.y.showTicks) canvas.verticalText(panel_.y.label, labelX, area_.y + 0.5 * area_.height, TextSize::Normal, style::kInk);
  else canvas.text(panel_.y.label, area_.x - 10, area_.y + 0.5 * area_.height, TextSize::Normal, style::kInk, HAlign::Right, VAlign::Middle);
  if (xTickLabels_)
    canvas.text(panel_.x.label, area_.x + 0.5 * area_.width, area_.bottom() + style::kTickLength_px + 32, TextSize::Normal,
                style::kInk, HAlign::Centre, VAlign::Top);
}

}  // namespace gss::io::plot
