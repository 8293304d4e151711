#pragma once
/** @file plot_figure.h
 *  What a figure of `gssrtk plot` shows, as plain data (no MRPT): panels stacked top to bottom,
 *  each with axes, data series, colour bands and text labels, and one legend under the title. The
 *  CLI builds a Figure (plot_figures.h) and hands it to libgss_plot.so (plot_plugin.h), which draws
 *  it with mrpt::img::CImage and writes a PNG. */
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gss/io/plot_axis.h"

namespace gss::io::plot {

struct Colour {
  std::uint8_t r = 0, g = 0, b = 0;
};

/** Distinct colours for overlaid series (the "tab10" qualitative palette), in order. */
Colour seriesColour(std::size_t index);

/** One data series: a polyline and/or dots. A NaN x or y ends the current line (a gap). */
struct Series {
  std::string label;  ///< legend text; empty: not in the legend
  Colour colour;
  bool line = true;           ///< connect consecutive points
  double lineWidth_px = 2.0;
  double dotRadius_px = 0.0;  ///< > 0: a filled dot at each point
  std::vector<double> x, y;   ///< Sky panels: x = azimuth [deg], y = elevation [deg]
};

/** A vertical stripe over the whole height of a panel, x0..x1 in data units (e.g. Q against time). */
struct Band {
  double x0 = 0, x1 = 0;
  Colour colour;
};

/** Text centred at a data point (e.g. a PRN at the end of its sky track). */
struct TextLabel {
  double x = 0, y = 0;
  std::string text;
  Colour colour;
};

enum class AxisKind { Number, ClockTime };  ///< ClockTime: seconds of day printed hh:mm:ss

struct Axis {
  std::string label;                ///< with the unit, e.g. "east error [m]"
  AxisKind kind = AxisKind::Number;
  std::optional<Interval> range;    ///< fixed range; else from the data, widened to nice ticks
  bool includeZero = false;         ///< a fitted range reaches 0 (e.g. a ratio)
  double minTickStep = 0.0;         ///< e.g. 1 for counts: no 0.5 ticks
  bool showTicks = true;
};

enum class PanelKind {
  Cartesian,  ///< x/y axes with ticks and grid
  Sky         ///< polar azimuth/elevation: zenith at the centre, 0/30/60 deg rings, N/E/S/W
};

struct Panel {
  PanelKind kind = PanelKind::Cartesian;
  Axis x, y;
  bool equalScale = false;    ///< one data unit spans as many pixels on x as on y (maps)
  double heightWeight = 1.0;  ///< share of the figure height among the panels
  std::vector<Band> bands;    ///< drawn first, under the grid
  std::vector<Series> series;
  std::vector<TextLabel> labels;
};

/** An entry of the figure legend that is not a series (e.g. a band colour). */
struct LegendEntry {
  std::string label;
  Colour colour;
};

struct Figure {
  int width_px = 1200, height_px = 900;
  std::string title;
  std::string subtitle;  ///< one smaller line under the title (inputs, reference)
  std::vector<Panel> panels;
  std::vector<LegendEntry> extraLegend;  ///< shown after the labelled series
  bool sharedX = false;                  ///< stacked panels share the x axis: labels on the bottom one only
};

}  // namespace gss::io::plot
