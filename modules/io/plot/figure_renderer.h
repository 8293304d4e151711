#pragma once
/** @file figure_renderer.h
 *  Lays out a Figure on a Canvas: the title and subtitle, one legend (every labelled series of
 *  every panel, then the extra entries; wrapped into centred rows), and the panels stacked top to
 *  bottom in proportion to their height weights. */
#include <vector>

#include "canvas.h"
#include "gss/io/plot_figure.h"

namespace gss::io::plot {

class FigureRenderer {
 public:
  explicit FigureRenderer(const Figure& figure) : figure_(figure) {}
  void draw(Canvas& canvas) const;

 private:
  struct LegendItem {
    std::string label;
    Colour colour;
    enum class Swatch { Line, Dot, Box } swatch = Swatch::Box;
  };
  std::vector<LegendItem> legendItems() const;
  /** Draws the legend from `top` [px]; returns the y just below it. */
  int drawLegend(Canvas& canvas, int top) const;
  void drawPanels(Canvas& canvas, int top) const;

  const Figure& figure_;
};

}  // namespace gss::io::plot
