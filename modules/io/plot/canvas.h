#pragma once
/** @file canvas.h
 *  An RGB drawing surface for figures: an mrpt::img::CImage whose OpenCV matrix receives
 *  anti-aliased lines, dots and Hershey text (CImage's own primitives are not anti-aliased and its
 *  bitmap fonts are at most 10x20 px). Coordinates are pixels, x right, y down, sub-pixel precise.
 *  Drawing can be clipped to a rectangle (a plot area). */
#include <string>

#include <mrpt/img/CImage.h>

#include "gss/io/plot_figure.h"

namespace gss::io::plot {

struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  int right() const { return x + width; }
  int bottom() const { return y + height; }
};

enum class TextSize { Small, Normal, Large, Title };
enum class HAlign { Left, Centre, Right };
enum class VAlign { Top, Middle, Bottom };

class Canvas {
 public:
  Canvas(int width_px, int height_px);

  int width() const { return width_; }
  int height() const { return height_; }

  /** Limits the following drawing to `r` until clearClip(). */
  void clipTo(const PixelRect& r) { clip_ = r; }
  void clearClip() { clip_ = {0, 0, width_, height_}; }

  void line(double x0, double y0, double x1, double y1, Colour c, double width_px);
  void dot(double x, double y, double radius_px, Colour c);
  void circle(double x, double y, double radius_px, Colour c, double width_px);
  void fillRect(const PixelRect& r, Colour c);
  void frameRect(const PixelRect& r, Colour c);

  /** Width and height [px] of `text` (height: ascent + descent). */
  void measure(const std::string& text, TextSize size, int& width_px, int& height_px) const;
  /** `text` anchored at (x, y) by the alignments; `halo` first draws a thick white outline so that
   *  the text stays readable over lines. */
  void text(const std::string& text, double x, double y, TextSize size, Colour c, HAlign h = HAlign::Left,
            VAlign v = VAlign::Top, bool halo = false);
  /** `text` turned 90 degrees counter-clockwise (reads bottom to top), centred at (x, y). */
  void verticalText(const std::string& text, double x, double y, TextSize size, Colour c);

  /** Writes the image; false when the encoder fails. The format follows the extension. */
  bool save(const std::string& path) const;

 private:
  /** (x, y) within radius_px (plus a margin) of the clip rectangle: worth drawing. */
  bool insideClip(double x, double y, double radius_px) const;

  int width_, height_;
  PixelRect clip_;
  mrpt::img::CImage image_;
};

}  // namespace gss::io::plot
