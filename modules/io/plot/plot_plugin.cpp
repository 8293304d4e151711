// Entry point of libgss_plot.so: draws a Figure and writes the PNG under a temporary name that is
// renamed at the end, so that an error never leaves a half-written figure.
#include "gss/io/plot_plugin.h"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "canvas.h"
#include "figure_renderer.h"

namespace gss::io::plot {

namespace {

namespace fs = std::filesystem;

constexpr int kMinSize_px = 200, kMaxSize_px = 8000;

void writePng(const Figure& figure, const std::string& path) {
  if (figure.width_px < kMinSize_px || figure.height_px < kMinSize_px || figure.width_px > kMaxSize_px ||
      figure.height_px > kMaxSize_px)
    throw std::runtime_error(path + ": figure size " + std::to_string(figure.width_px) + "x" +
                             std::to_string(figure.height_px) + " px outside " + std::to_string(kMinSize_px) + ".." +
                             std::to_string(kMaxSize_px));
  const fs::path out(path);
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error("cannot write " + path + ": no folder " + dir.string());
  Canvas canvas(figure.width_px, figure.height_px);
  FigureRenderer(figure).draw(canvas);
  // The encoder is chosen by the extension: the temporary name ends in .png whatever `path` is.
  const fs::path tmp = dir / ("." + out.filename().string() + ".tmp-" + std::to_string(::getpid()) + ".png");
  if (!canvas.save(tmp.string())) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + " (PNG encoder failed)");
  }
  fs::rename(tmp, out, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + ": rename failed");
  }
}

const PlotPluginApi kApi = [] {
  PlotPluginApi api;
  api.writePng = &writePng;
  return api;
}();

}  // namespace

}  // namespace gss::io::plot

extern "C" const gss::io::plot::PlotPluginApi* gss_plot_plugin_api() { return &gss::io::plot::kApi; }
