#pragma once
/** @file png_image.h
 *  A minimal PNG reader for tests (zlib only, no MRPT/OpenCV in the test): 8-bit grey, RGB or RGBA,
 *  non-interlaced, which is what OpenCV writes. Checks the signature and the chunk layout, inflates
 *  IDAT and undoes the per-row filters (PNG spec section 9: None, Sub, Up, Average, Paeth). */
#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

namespace gss::test {

struct PngImage {
  int width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;  ///< rows top to bottom, `channels` bytes per pixel
  std::string error;                 ///< empty when the file was read

  bool ok() const { return error.empty(); }
  /** Pixel as 0xRRGGBB (grey repeated). */
  std::uint32_t rgb(int x, int y) const {
    const std::uint8_t* p = &pixels[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * std::size_t(channels)];
    if (channels < 3) return std::uint32_t(p[0]) * 0x010101u;
    return (std::uint32_t(p[0]) << 16) | (std::uint32_t(p[1]) << 8) | p[2];
  }
  std::set<std::uint32_t> distinctColours() const {
    std::set<std::uint32_t> c;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) c.insert(rgb(x, y));
    return c;
  }
  /** Pixels within `tolerance` (per channel) of 0xRRGGBB. */
  std::size_t countNear(std::uint32_t colour, int tolerance = 0) const {
    std::size_t n = 0;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const std::uint32_t c = rgb(x, y);
        bool near = true;
        for (int shift : {0, 8, 16}) near = near && std::abs(int((c >> shift) & 255u) - int((colour >> shift) & 255u)) <= tolerance;
        n += near;
      }
    return n;
  }
};

namespace detail {
inline std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}
inline int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}
}  // namespace detail

inline PngImage readPng(const std::string& path) {
  PngImage img;
  std::ifstream f(path, std::ios::binary);
  const std::vector<std::uint8_t> d((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  static const std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (d.size() < 8 || !std::equal(kSignature, kSignature + 8, d.begin())) return img.error = "not a PNG signature", img;
  std::vector<std::uint8_t> z;
  int bitDepth = 0, colourType = 0, interlace = 0;
  bool sawEnd = false;
  for (std::size_t at = 8; at + 12 <= d.size() && !sawEnd;) {
    const std::uint32_t len = detail::be32(&d[at]);
    if (at + 12 + len > d.size()) return img.error = "truncated chunk", img;
    const std::string type(d.begin() + long(at + 4), d.begin() + long(at + 8));
    const std::uint8_t* body = &d[at + 8];
    if (type == "IHDR" && len >= 13) {
      img.width = int(detail::be32(body)), img.height = int(detail::be32(body + 4));
      bitDepth = body[8], colourType = body[9], interlace = body[12];
    } else if (type == "IDAT") {
      z.insert(z.end(), body, body + len);
    } else if (type == "IEND") {
      sawEnd = true;
    }
    at += 12 + len;
  }
  if (!sawEnd) return img.error = "no IEND chunk", img;
  img.channels = colourType == 0 ? 1 : colourType == 2 ? 3 : colourType == 6 ? 4 : 0;
  if (bitDepth != 8 || img.channels == 0 || interlace != 0 || img.width <= 0 || img.height <= 0)
    return img.error = "unsupported PNG layout", img;
  const std::size_t stride = std::size_t(img.width) * std::size_t(img.channels);
  std::vector<std::uint8_t> raw((stride + 1) * std::size_t(img.height));
  uLongf rawSize = uLongf(raw.size());
  if (uncompress(raw.data(), &rawSize, z.data(), uLong(z.size())) != Z_OK || rawSize != raw.size())
    return img.error = "IDAT does not inflate to the image size", img;
  img.pixels.resize(stride * std::size_t(img.height));
  const int bpp = img.channels;
  for (std::size_t y = 0; y < std::size_t(img.height); ++y) {
    const std::uint8_t filter = raw[y * (stride + 1)];
    const std::uint8_t* in = &raw[y * (stride + 1) + 1];
    std::uint8_t* out = &img.pixels[y * stride];
    const std::uint8_t* up = y ? out - stride : nullptr;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= std::size_t(bpp) ? out[i - std::size_t(bpp)] : 0, b = up ? up[i] : 0;
      const int c = up && i >= std::size_t(bpp) ? up[i - std::size_t(bpp)] : 0;
      int v = in[i];
      switch (filter) {
        case 0: break;
        case 1: v += a; break;
        case 2: v += b; break;
        case 3: v += (a + b) / 2; break;
        case 4: v += detail::paeth(a, b, c); break;
        default: return img.error = "bad row filter", img;
      }
      out[i] = std::uint8_t(v);
    }
  }
  return img;
}

}  // namespace gss::test
