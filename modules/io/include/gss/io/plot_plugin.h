#pragma once
/** @file plot_plugin.h
 *  MRPT-free entry point of libgss_plot.so, the figure renderer (mrpt::img::CImage, OpenCV
 *  underneath). The CLI does not link MRPT (see gss/obs/rawlog_plugin.h for the cost), so it loads
 *  this library with dlopen for `gssrtk plot` and `gssrtk demo` only. */
#include <string>

#include "gss/io/plot_figure.h"

namespace gss::io::plot {

/** Function table of the plot library. Errors are thrown as std::runtime_error. */
struct PlotPluginApi {
  static constexpr int kAbiVersion = 1;
  int abiVersion = kAbiVersion;
  /** Draws `figure` and writes it as a PNG to `path`: written under a temporary name in the same
   *  folder and renamed, so a failure never leaves a half-written file. */
  void (*writePng)(const Figure& figure, const std::string& path) = nullptr;
};

}  // namespace gss::io::plot

/** The symbol a loader looks up with dlsym. */
extern "C" const gss::io::plot::PlotPluginApi* gss_plot_plugin_api();
