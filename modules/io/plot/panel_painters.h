#pragma once
/** @file panel_painters.h
 *  Drawing of one panel of a figure into its pixel rectangle: Cartesian axes (frame, grid, ticks,
 *  tick labels, axis labels, bands, series, labels) and the polar sky plot. */
#include <functional>

#include "canvas.h"
#include "gss/io/plot_figure.h"

namespace gss::io::plot {

/** Pixel position of a data point. */
using ToPixel = std::function<void(double x, double y, double& px, double& py)>;

/** Polylines of `s` (broken at NaN points; a point alone becomes a dot) and its dots. */
void drawSeries(Canvas& canvas, const Series& s, const ToPixel& toPixel);

/** Colours and sizes shared by the painters. */
namespace style {
constexpr Colour kInk{0, 0, 0};
constexpr Colour kTickText{40, 40, 40};
constexpr Colour kGrid{222, 222, 222};
constexpr Colour kZeroLine{150, 150, 150};
constexpr int kTickLength_px = 6;
}  // namespace style

/** Range of the finite x values of the panel's series and bands; nullopt when there are none. */
std::optional<Interval> dataXRange(const Panel& p);

/** Frame range of an x axis from its data range: exact for clock time (at least 60 s wide), nice
 *  ticks for numbers. */
Interval finishXRange(const Axis& axis, std::optional<Interval> data);

class CartesianPainter {
 public:
  /** `xRange`: the figure-wide x range for shared axes (else the panel's own). `xTickLabels`:
   *  print the x tick labels and the x axis label under this panel. */
  CartesianPainter(const Panel& panel, const PixelRect& area, Interval xRange, bool xTickLabels);
  void paint(Canvas& canvas) const;
  /** Width [px] of the widest y tick label (the figure makes room for it on the left). */
  int yTickLabelWidth(const Canvas& canvas) const;

 private:
  void paintGrid(Canvas& canvas) const;
  void paintAxes(Canvas& canvas) const;
  std::string xTickText(double v) const;

  const Panel& panel_;
  PixelRect area_;
  Interval x_, y_;
  Ticks xTicks_, yTicks_;
  bool xTickLabels_;
};

class SkyPainter {
 public:
  SkyPainter(const Panel& panel, const PixelRect& area);
  void paint(Canvas& canvas) const;

 private:
  void paintGrid(Canvas& canvas) const;
  /** Pixel of azimuth/elevation [deg]: zenith at the centre, horizon on the outer ring, north up,
   *  east right: r = R (90 - el) / 90, px = cx + r sin(az), py = cy - r cos(az). */
  void toPixel(double az_deg, double el_deg, double& px, double& py) const;

  const Panel& panel_;
  double cx_, cy_, radius_;
};

}  // namespace gss::io::plot
