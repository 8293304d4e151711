#pragma once
/** @file cmd_plot.h
 *  `gssrtk plot errors|track|timeline|sky`: PNG figures of solutions (.pos) and of the rover's sky.
 *  The data work (reading, errors against truth, SPP az/el) happens here and in gss::io::plot; the
 *  drawing in libgss_plot.so, loaded at run time (the CLI does not link MRPT). */
#include <string>
#include <vector>

#include "gss/io/solution_eval.h"

namespace gss::app {

/** Arguments after "plot". Exit codes: 0 ok, 2 usage, 3 input error (unreadable file, empty
 *  solution, no epoch in common with the truth), 1 output error or no plot library. No figure
 *  file is written unless the command succeeds. */
int runPlot(const std::vector<std::string>& args);
void printPlotHelp();

/** A solution to draw and its legend text. */
struct LabelledPos {
  std::string path, label;
};

/** For `gssrtk demo`: `dir`/errors.png (every solution against `truth`) and `dir`/track.png (of
 *  `trackPos`). Returns the files written; none, with the reason in `note`, when the plot library
 *  cannot be loaded or a figure fails (the demo goes on without figures). */
std::vector<std::string> writeDemoPlots(const std::vector<LabelledPos>& solutions, const io::TruthTrajectory& truth,
                                        const std::string& trackPos, const std::string& dir, std::string& note);

}  // namespace gss::app
