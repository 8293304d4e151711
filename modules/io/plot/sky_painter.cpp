#include <algorithm>
#include <cmath>
#include <string>

#include "panel_painters.h"

namespace gss::io::plot {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kOuterMargin_px = 48.0;  // room for N/E/S/W and the azimuth numbers
constexpr Colour kRing{175, 175, 175};
constexpr Colour kSpoke{220, 220, 220};
constexpr Colour kAzimuthText{110, 110, 110};

/** Text followed by a small ring (the Hershey fonts have no degree sign). */
void degreeText(Canvas& c, const std::string& t, double x, double y, HAlign h, VAlign v, Colour colour) {
  int w = 0, hgt = 0;
  c.measure(t, TextSize::Small, w, hgt);
  const double shift = h == HAlign::Centre ? -4.0 : h == HAlign::Right ? -8.0 : 0.0;  // keep the ring inside the anchor
  c.text(t, x + shift, y, TextSize::Small, colour, h, v, true);
  const double left = h == HAlign::Left ? x : h == HAlign::Centre ? x + shift - 0.5 * w : x + shift - w;
  const double top = v == VAlign::Top ? y : v == VAlign::Middle ? y - 0.5 * hgt : y - hgt;
  c.circle(left + w + 4.0, top + 3.0, 2.2, colour, 1);
}
}  // namespace

SkyPainter::SkyPainter(const Panel& panel, const PixelRect& area)
    : panel_(panel), cx_(area.x + 0.5 * area.width), cy_(area.y + 0.5 * area.height),
      radius_(std::max(10.0, 0.5 * std::min(area.width, area.height) - kOuterMargin_px)) {}

void SkyPainter::toPixel(double az_deg, double el_deg, double& px, double& py) const {
  const double r = radius_ * (90.0 - std::clamp(el_deg, 0.0, 90.0)) / 90.0;
  px = cx_ + r * std::sin(az_deg * kDegToRad);
  py = cy_ - r * std::cos(az_deg * kDegToRad);
}

void SkyPainter::paintGrid(Canvas& canvas) const {
  for (int az = 0; az < 360; az += 30) {
    double px = 0, py = 0;
    toPixel(az, 0, px, py);
    canvas.line(cx_, cy_, px, py, kSpoke, 1);
    if (az % 90 == 0) continue;  // N/E/S/W instead
    const double ux = std::sin(az * kDegToRad), uy = -std::cos(az * kDegToRad);
    degreeText(canvas, std::to_string(az), cx_ + (radius_ + 18) * ux, cy_ + (radius_ + 18) * uy, HAlign::Centre,
               VAlign::Middle, kAzimuthText);
  }
  for (int el : {60, 30}) canvas.circle(cx_, cy_, radius_ * (90.0 - el) / 90.0, kRing, 1);
  canvas.circle(cx_, cy_, radius_, style::kInk, 2);
  canvas.dot(cx_, cy_, 2.0, kRing);
  // Elevation of each ring, just right of the north spoke.
  for (int el : {0, 30, 60}) {
    const double r = radius_ * (90.0 - el) / 90.0;
    degreeText(canvas, "el " + std::to_string(el), cx_ + 5, cy_ - r + 3, HAlign::Left, VAlign::Top, style::kTickText);
  }
  const double d = radius_ + 20;
  canvas.text("N", cx_, cy_ - d, TextSize::Large, style::kInk, HAlign::Centre, VAlign::Middle);
  canvas.text("E", cx_ + d, cy_, TextSize::Large, style::kInk, HAlign::Centre, VAlign::Middle);
  canvas.text("S", cx_, cy_ + d, TextSize::Large, style::kInk, HAlign::Centre, VAlign::Middle);
  canvas.text("W", cx_ - d, cy_, TextSize::Large, style::kInk, HAlign::Centre, VAlign::Middle);
}

void SkyPainter::paint(Canvas& canvas) const {
  paintGrid(canvas);
  const ToPixel toPixel = [this](double az, double el, double& px, double& py) { this->toPixel(az, el, px, py); };
  for (const Series& s : panel_.series) drawSeries(canvas, s, toPixel);
  for (const TextLabel& l : panel_.labels) {
    double px = 0, py = 0;
    toPixel(l.x, l.y, px, py);
    canvas.text(l.text, px + 7, py - 4, TextSize::Small, l.colour, HAlign::Left, VAlign::Bottom, true);
  }
}

}  // namespace gss::io::plot
