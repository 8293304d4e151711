#include "figure_renderer.h"

#include <algorithm>

#include "panel_painters.h"

namespace gss::io::plot {

namespace {
constexpr int kLeftMargin_px = 115;    // y tick labels and the vertical y label
constexpr int kRightMargin_px = 35;
constexpr int kBottomMargin_px = 80;   // x tick labels and the x label
constexpr int kSharedGap_px = 26;      // between panels sharing the x axis
constexpr int kGap_px = 85;            // between panels with their own x labels
constexpr int kLegendRow_px = 28;
constexpr int kSwatch_px = 28;
constexpr Colour kSubtitle{80, 80, 80};
}  // namespace

std::vector<FigureRenderer::LegendItem> FigureRenderer::legendItems() const {
  std::vector<LegendItem> items;
  for (const Panel& p : figure_.panels)
    for (const Series& s : p.series) {
      if (s.label.empty()) continue;
      if (std::any_of(items.begin(), items.end(), [&](const LegendItem& i) { return i.label == s.label; })) continue;
      items.push_back({s.label, s.colour, s.line ? LegendItem::Swatch::Line : LegendItem::Swatch::Dot});
    }
  for (const LegendEntry& e : figure_.extraLegend) items.push_back({e.label, e.colour, LegendItem::Swatch::Box});
  return items;
}

int FigureRenderer::drawLegend(Canvas& canvas, int top) const {
  const std::vector<LegendItem> items = legendItems();
  // Rows of entries that fit the width, each row centred.
  std::vector<std::vector<std::size_t>> rows(1);
  std::vector<int> widths(items.size());
  int rowWidth = 0;
  const int maxWidth = canvas.width() - 2 * 40;
  for (std::size_t i = 0; i < items.size(); ++i) {
    int w = 0, h = 0;
    canvas.measure(items[i].label, TextSize::Normal, w, h);
    widths[i] = kSwatch_px + 8 + w + 30;
    if (!rows.back().empty() && rowWidth + widths[i] > maxWidth) rows.emplace_back(), rowWidth = 0;
    rows.back().push_back(i);
    rowWidth += widths[i];
  }
  int y = top;
  for (const auto& row : rows) {
    if (row.empty()) continue;
    int total = 0;
    for (std::size_t i : row) total += widths[i];
    double x = 0.5 * (canvas.width() - total + 30);
    const double mid = y + 0.5 * kLegendRow_px;
    for (std::size_t i : row) {
      const LegendItem& it = items[i];
      if (it.swatch == LegendItem::Swatch::Line) canvas.line(x, mid, x + kSwatch_px, mid, it.colour, 3);
      else if (it.swatch == LegendItem::Swatch::Dot) canvas.dot(x + 0.5 * kSwatch_px, mid, 5.5, it.colour);
      else canvas.fillRect({int(x + 6), int(mid - 8), kSwatch_px - 12, 16}, it.colour);
      canvas.text(it.label, x + kSwatch_px + 8, mid, TextSize::Normal, style::kInk, HAlign::Left, VAlign::Middle);
      x += widths[i];
    }
    y += kLegendRow_px;
  }
  return y;
}

void FigureRenderer::drawPanels(Canvas& canvas, int top) const {
  const std::vector<Panel>& panels = figure_.panels;
  if (panels.empty()) return;
  const bool lastHasAxes = panels.back().kind == PanelKind::Cartesian;
  const int bottom = canvas.height() - (lastHasAxes ? kBottomMargin_px : 15);
  const int gap = figure_.sharedX ? kSharedGap_px : kGap_px;
  double weights = 0;
  for (const Panel& p : panels) weights += std::max(0.01, p.heightWeight);
  const double available = std::max(50.0, double(bottom - top - gap * int(panels.size() - 1)));

  // One x range for panels sharing the axis: the union of their data.
  std::optional<Interval> sharedData;
  for (const Panel& p : panels) {
    const std::optional<Interval> d = dataXRange(p);
    if (d) sharedData = sharedData ? Interval{std::min(sharedData->lo, d->lo), std::max(sharedData->hi, d->hi)} : *d;
  }
  const auto painterAt = [&](std::size_t i, int left, int y, int h) {
    const Panel& p = panels[i];
    const PixelRect area{left, y, canvas.width() - left - kRightMargin_px, h};
    const Interval x = finishXRange(p.x, figure_.sharedX ? sharedData : dataXRange(p));
    return CartesianPainter(p, area, x, !figure_.sharedX || i + 1 == panels.size());
  };
  const auto heightOf = [&](std::size_t i) { return int(available * std::max(0.01, panels[i].heightWeight) / weights); };
  // One left margin for all panels (aligned frames), wide enough for the widest y tick labels
  // and the vertical y label beside them (the y ticks depend on the panel height only).
  int left = kLeftMargin_px;
  for (std::size_t i = 0; i < panels.size(); ++i)
    if (panels[i].kind == PanelKind::Cartesian)
      left = std::max(left, painterAt(i, kLeftMargin_px, top, heightOf(i)).yTickLabelWidth(canvas) + 52);
  double y = top;
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int h = heightOf(i);
    if (panels[i].kind == PanelKind::Sky) SkyPainter(panels[i], {0, int(y), canvas.width(), h}).paint(canvas);
    else painterAt(i, left, int(y), h).paint(canvas);
    y += h + gap;
  }
}

void FigureRenderer::draw(Canvas& canvas) const {
  int y = 16, w = 0, h = 0;
  canvas.measure(figure_.title, TextSize::Title, w, h);
  canvas.text(figure_.title, 0.5 * canvas.width(), y, TextSize::Title, style::kInk, HAlign::Centre, VAlign::Top);
  y += h + 8;
  if (!figure_.subtitle.empty()) {
    canvas.measure(figure_.subtitle, TextSize::Small, w, h);
    canvas.text(figure_.subtitle, 0.5 * canvas.width(), y, TextSize::Small, kSubtitle, HAlign::Centre, VAlign::Top);
    y += h + 6;
  }
  y = drawLegend(canvas, y) + 8;
  drawPanels(canvas, y);
}

}  // namespace gss::io::plot
