#include "canvas.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace gss::io::plot {

namespace {

constexpr int kShiftBits = 4;  // OpenCV fixed-point coordinates: 1/16 px
constexpr double kSubPixel = 1 << kShiftBits;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

/** OpenCV stores CImage pixels as B, G, R. */
cv::Scalar bgr(Colour c) { return cv::Scalar(c.b, c.g, c.r); }

cv::Point fixedPoint(double x, double y) {
  return {int(std::lround(x * kSubPixel)), int(std::lround(y * kSubPixel))};
}

struct FontStyle {
  double scale;
  int thickness;
};

FontStyle fontStyle(TextSize s) {
  switch (s) {
    case TextSize::Small: return {0.52, 1};
    case TextSize::Normal: return {0.62, 1};
    case TextSize::Large: return {0.72, 2};
    case TextSize::Title: return {0.95, 2};
  }
  return {0.62, 1};
}

int thickness(double width_px) { return std::max(1, int(std::lround(width_px))); }

/** Liang-Barsky: shortens the segment to the box [x0, x1] x [y0, y1]; false when it misses the box.
 *  Keeps far-away points (a clipped error curve) from overflowing OpenCV's fixed-point integers. */
bool clipSegment(double& ax, double& ay, double& bx, double& by, double x0, double y0, double x1, double y1) {
  if (!std::isfinite(ax) || !std::isfinite(ay) || !std::isfinite(bx) || !std::isfinite(by)) return false;
  const double dx = bx - ax, dy = by - ay;
  double t0 = 0.0, t1 = 1.0;
  const double p[4] = {-dx, dx, -dy, dy}, q[4] = {ax - x0, x1 - ax, ay - y0, y1 - ay};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;  // parallel to this edge and outside it
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  bx = ax + t1 * dx, by = ay + t1 * dy;
  ax = ax + t0 * dx, ay = ay + t0 * dy;
  return true;
}

constexpr double kClipMargin_px = 16.0;  // beyond the clip rectangle, so that line ends look whole

}  // namespace

Canvas::Canvas(int width_px, int height_px)
    : width_(width_px), height_(height_px), clip_{0, 0, width_px, height_px},
      image_(unsigned(width_px), unsigned(height_px), mrpt::img::CH_RGB) {
  image_.filledRectangle(0, 0, width_px - 1, height_px - 1, mrpt::img::TColor(255, 255, 255));
}

void Canvas::line(double x0, double y0, double x1, double y1, Colour c, double width_px) {
  if (!clipSegment(x0, y0, x1, y1, clip_.x - kClipMargin_px, clip_.y - kClipMargin_px, clip_.right() + kClipMargin_px,
                   clip_.bottom() + kClipMargin_px))
    return;
  cv::Mat roi = image_.asCvMatRef()(cv::Rect(clip_.x, clip_.y, clip_.width, clip_.height));
  cv::line(roi, fixedPoint(x0 - clip_.x, y0 - clip_.y), fixedPoint(x1 - clip_.x, y1 - clip_.y), bgr(c),
           thickness(width_px), cv::LINE_AA, kShiftBits);
}

void Canvas::dot(double x, double y, double radius_px, Colour c) {
  if (!insideClip(x, y, radius_px)) return;
  cv::Mat roi = image_.asCvMatRef()(cv::Rect(clip_.x, clip_.y, clip_.width, clip_.height));
  cv::circle(roi, fixedPoint(x - clip_.x, y - clip_.y), int(std::lround(radius_px * kSubPixel)), bgr(c), cv::FILLED,
             cv::LINE_AA, kShiftBits);
}

void Canvas::circle(double x, double y, double radius_px, Colour c, double width_px) {
  if (!insideClip(x, y, 0.0) || !(radius_px < 1e5)) return;
  cv::Mat roi = image_.asCvMatRef()(cv::Rect(clip_.x, clip_.y, clip_.width, clip_.height));
  cv::circle(roi, fixedPoint(x - clip_.x, y - clip_.y), int(std::lround(radius_px * kSubPixel)), bgr(c),
             thickness(width_px), cv::LINE_AA, kShiftBits);
}

bool Canvas::insideClip(double x, double y, double radius_px) const {
  const double m = kClipMargin_px + std::max(0.0, radius_px);
  return x >= clip_.x - m && x <= clip_.right() + m && y >= clip_.y - m && y <= clip_.bottom() + m;
}

void Canvas::fillRect(const PixelRect& r, Colour c) {
  cv::rectangle(image_.asCvMatRef(), cv::Rect(r.x, r.y, r.width, r.height), bgr(c), cv::FILLED);
}

void Canvas::frameRect(const PixelRect& r, Colour c) {
  cv::rectangle(image_.asCvMatRef(), cv::Rect(r.x, r.y, r.width + 1, r.height + 1), bgr(c), 1);
}

void Canvas::measure(const std::string& text, TextSize size, int& width_px, int& height_px) const {
  const FontStyle f = fontStyle(size);
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, kFont, f.scale, f.thickness, &baseline);
  width_px = s.width;
  height_px = s.height + baseline;
}

void Canvas::text(const std::string& text, double x, double y, TextSize size, Colour c, HAlign h, VAlign v,
                  bool halo) {
  const FontStyle f = fontStyle(size);
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, kFont, f.scale, f.thickness, &baseline);
  const double left = h == HAlign::Left ? x : h == HAlign::Centre ? x - 0.5 * s.width : x - s.width;
  // putText takes the baseline; glyphs rise s.height above it and descenders reach baseline below.
  const double base = v == VAlign::Top ? y + s.height : v == VAlign::Middle ? y + 0.5 * s.height : y - baseline;
  const cv::Point at(int(std::lround(left)), int(std::lround(base)));
  cv::Mat& m = image_.asCvMatRef();
  if (halo) cv::putText(m, text, at, kFont, f.scale, cv::Scalar(255, 255, 255), f.thickness + 3, cv::LINE_AA);
  cv::putText(m, text, at, kFont, f.scale, bgr(c), f.thickness, cv::LINE_AA);
}

void Canvas::verticalText(const std::string& text, double x, double y, TextSize size, Colour c) {
  const FontStyle f = fontStyle(size);
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, kFont, f.scale, f.thickness, &baseline);
  cv::Mat strip(s.height + baseline + 4, s.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(strip, text, cv::Point(2, 2 + s.height), kFont, f.scale, bgr(c), f.thickness, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  // Darkest of text and background: dark text on the white margin, without a white box.
  cv::Rect at(int(std::lround(x - 0.5 * turned.cols)), int(std::lround(y - 0.5 * turned.rows)), turned.cols, turned.rows);
  at &= cv::Rect(0, 0, width_, height_);
  if (at.width <= 0 || at.height <= 0) return;
  cv::Mat& m = image_.asCvMatRef();
  cv::Mat target = m(at);
  cv::min(target, turned(cv::Rect(0, 0, at.width, at.height)), target);
}

bool Canvas::save(const std::string& path) const {
  // OpenCV's encoder directly, for the strongest PNG compression (CImage::saveToFile takes only a
  // JPEG quality): figures are mostly flat colour and shrink to about half.
  try {
    return cv::imwrite(path, image_.asCvMatRef(), {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const std::exception&) {  // cv::Exception for an unknown extension or a failed write
    return false;
  }
}

}  // namespace gss::io::plot
