// gssrtk plot: builds a figure (gss::io::plot) from .pos files, truth or RINEX, then has
// libgss_plot.so draw it. Every input is read and checked before the plot library is loaded.
#include "cmd_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "cli_args.h"
#include "cmd_eval.h"
#include "gss/gnss/constants.h"
#include "gss/gnss/error.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/median.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/io/plot_figures.h"
#include "gss/io/plot_plugin.h"
#include "plugin_loader.h"

namespace gss::app {

namespace {

namespace fs = std::filesystem;
using io::plot::Figure;

constexpr PluginLocation kPlotPlugin = {"libgss_plot.so", "GSS_PLOT_PLUGIN",
#ifdef GSS_PLOT_PLUGIN_BUILD_PATH
                                        GSS_PLOT_PLUGIN_BUILD_PATH,
#else
                                        nullptr,
#endif
                                        "gss_plot_plugin_api", "plot library"};

/** Thrown when no figure can be drawn (exit code 1, not an input error). */
class PlotUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const io::plot::PlotPluginApi& plotPlugin() {
  try {
    static const io::plot::PlotPluginApi& api = loadPluginApi<io::plot::PlotPluginApi>(kPlotPlugin);
    return api;
  } catch (const gnss::InputError& e) {
    throw PlotUnavailable(e.what());
  }
}

struct PlotArgs {
  bool help = false;
  std::string kind;  ///< errors | track | timeline | sky
  std::vector<LabelledPos> solutions;
  std::string truth, out, rover;
  std::vector<std::string> nav;
  std::optional<Eigen::Vector3d> originEcef_m;
  std::optional<double> limit_m;
  double interval_s = 10.0;
  double maxGap_s = io::TruthTrajectory::kDefaultMaxGap_s;
  int width_px = 0, height_px = 0;  ///< 0: the figure's default
};

/** "A.pos" or "A.pos,label" (the first comma after the last '/'); the default label is the file stem. */
LabelledPos parseSolutionArg(const std::string& v) {
  const std::size_t slash = v.rfind('/');
  const std::size_t comma = v.find(',', slash == std::string::npos ? 0 : slash);
  LabelledPos s;
  s.path = v.substr(0, comma);
  s.label = comma == std::string::npos ? fs::path(s.path).stem().string() : v.substr(comma + 1);
  if (s.path.empty()) throw UsageError("--sol: empty file name in '" + v + "'");
  if (s.label.empty()) s.label = fs::path(s.path).stem().string();
  return s;
}

void parseSize(const std::string& v, PlotArgs& a) {
  const std::size_t x = v.find('x');
  if (x == std::string::npos) throw UsageError("--size: expected WIDTHxHEIGHT in pixels, e.g. 1600x1000");
  const double w = parseNumber(v.substr(0, x), "--size"), h = parseNumber(v.substr(x + 1), "--size");
  if (w < 400 || h < 300 || w > 8000 || h > 8000 || w != std::floor(w) || h != std::floor(h))
    throw UsageError("--size: width in 400..8000 and height in 300..8000 whole pixels");
  a.width_px = int(w), a.height_px = int(h);
}

void checkPlotArgs(PlotArgs& a) {
  if (a.kind != "errors" && a.kind != "track" && a.kind != "timeline" && a.kind != "sky")
    throw UsageError("unknown figure '" + a.kind + "' (errors, track, timeline, sky; see gssrtk plot --help)");
  if (a.kind == "sky") {
    if (a.rover.empty()) throw UsageError("plot sky needs --rover FILE");
    if (a.nav.empty()) throw UsageError("plot sky needs --nav FILE");
    if (!a.solutions.empty()) throw UsageError("plot sky takes --rover and --nav, not --sol");
  } else {
    if (a.solutions.empty()) throw UsageError("plot " + a.kind + " needs --sol S.pos");
    if (a.kind != "errors" && a.solutions.size() > 1) throw UsageError("plot " + a.kind + " takes one --sol");
    if (a.kind == "errors" && a.truth.empty()) throw UsageError("plot errors needs --truth T");
  }
  if (a.out.empty()) a.out = a.kind + ".png";
  if (fs::path(a.out).extension() != ".png") throw UsageError("--out: the figure is a PNG; name it *.png");
}

PlotArgs parsePlotArgs(const std::vector<std::string>& args) {
  PlotArgs a;
  std::vector<std::string> rest = args;
  if (!rest.empty() && rest.front().rfind("-", 0) != 0) a.kind = rest.front(), rest.erase(rest.begin());
  for (OptionReader opt(rest); opt.next();) {
    const std::string& arg = opt.name();
    if (arg == "--help" || arg == "-h") { a.help = true; continue; }
    if (arg == "--sol") a.solutions.push_back(parseSolutionArg(opt.value()));
    else if (arg == "--truth") a.truth = opt.value();
    else if (arg == "--out") a.out = opt.value();
    else if (arg == "--rover") a.rover = opt.value();
    else if (arg == "--nav") for (const std::string& n : opt.valueAndFollowing()) a.nav.push_back(n);
    else if (arg == "--origin") a.originEcef_m = parseTriple(opt.value(), "--origin");
    else if (arg == "--size") parseSize(opt.value(), a);
    else if (arg == "--ylim" || arg == "--interval" || arg == "--max-gap") {
      const double v = parseNumber(opt.value(), arg);
      if (!(v > 0)) throw UsageError(arg + " must be > 0");
      if (arg == "--ylim") a.limit_m = v;
      else if (arg == "--interval") a.interval_s = v;
      else a.maxGap_s = v;
    } else throw UsageError("unknown option '" + arg + "' (see gssrtk plot --help)");
  }
  if (a.help) return a;
  if (a.kind.empty()) throw UsageError("which figure? gssrtk plot errors|track|timeline|sky (see gssrtk plot --help)");
  checkPlotArgs(a);
  return a;
}

std::vector<io::SolutionEpoch> readSolution(const std::string& path) {
  std::vector<io::SolutionEpoch> rows = io::readPosFile(path);
  if (rows.empty()) throw gnss::InputError(path, 0, "no solution epochs to plot");
  return rows;
}

/** Errors of `path` against `truth`; InputError when no epoch has truth. */
io::plot::LabelledErrors solutionErrors(const LabelledPos& sol, const io::TruthTrajectory& truth,
                                        const std::string& truthName) {
  io::plot::LabelledErrors e;
  const std::vector<io::SolutionEpoch> rows = readSolution(sol.path);
  io::SolutionEvaluator(truth).evaluate(rows, &e.errors);
  if (e.errors.empty())
    throw gnss::InputError(sol.path, 0, "no epoch in common with the truth " + truthName + " (" +
                                            std::to_string(rows.size()) + " epochs read)");
  double sum2[3] = {0, 0, 0};
  for (const io::EpochError& x : e.errors)
    for (int i = 0; i < 3; ++i) sum2[i] += x.enu_m[i] * x.enu_m[i];
  const double n = double(e.errors.size());
  char rms[160];
  std::snprintf(rms, sizeof rms, "  (RMS E %.3f, N %.3f, U %.3f m)", std::sqrt(sum2[0] / n), std::sqrt(sum2[1] / n),
                std::sqrt(sum2[2] / n));
  e.label = sol.label + rms;
  return e;
}

std::vector<io::plot::LabelledErrors> allErrors(const std::vector<LabelledPos>& solutions,
                                                const io::TruthTrajectory& truth, const std::string& truthName) {
  std::vector<io::plot::LabelledErrors> all;
  for (const LabelledPos& s : solutions) all.push_back(solutionErrors(s, truth, truthName));
  return all;
}

Figure errorsAgainst(const std::vector<io::plot::LabelledErrors>& errors, const std::string& truthName,
                     std::optional<double> limit_m) {
  std::string subtitle = "reference: " + fs::path(truthName).filename().string();
  if (limit_m) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "; y axes clipped to +-%g m", *limit_m);
    subtitle += buf;
  }
  return io::plot::errorsFigure(errors, subtitle, limit_m);
}

/** A y limit that shows the typical solution, not the worst: 1.5 x the median over the solutions
 *  of each one's 95th percentile |error| (any axis), rounded up to a 1-2-5 number. */
double typicalLimit_m(const std::vector<io::plot::LabelledErrors>& errors) {
  std::vector<double> p95;
  for (const io::plot::LabelledErrors& s : errors) {
    std::vector<double> m;
    for (const io::EpochError& e : s.errors) m.push_back(e.enu_m.cwiseAbs().maxCoeff());
    p95.push_back(io::errorStats(m).p95_m);
  }
  const double raw = std::max(0.01, 1.5 * gnss::medianInPlace(p95));
  return io::plot::niceRange({0.0, raw}, 1).hi;
}

std::string llhText(const Eigen::Vector3d& ecef_m) {
  const gnss::Geodetic g = gnss::ecefToGeodetic(ecef_m);
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.7f, %.7f deg, %.3f m", g.lat_rad / gnss::kDegToRad, g.lon_rad / gnss::kDegToRad,
                g.height_m);
  return buf;
}

Figure trackFigure(const std::string& path, const std::optional<Eigen::Vector3d>& origin) {
  const std::vector<io::SolutionEpoch> rows = readSolution(path);
  const Eigen::Vector3d o = origin.value_or(rows.front().position_m);
  const std::string subtitle = fs::path(path).filename().string() + ", " + std::to_string(rows.size()) + " epochs; origin " +
                               (origin ? "" : "(first epoch) ") + llhText(o);
  return io::plot::trackFigure(rows, o, subtitle);
}

std::string clockText(const gnss::GpsTime& t) {
  const gnss::CalendarTime c = t.toCalendar();
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%02d", c.year, c.month, c.day, c.hour, c.minute,
                int(c.second));
  return buf;
}

Figure timelineFigure(const std::string& path) {
  const std::vector<io::SolutionEpoch> rows = readSolution(path);
  return io::plot::timelineFigure(rows, fs::path(path).filename().string() + ", " + std::to_string(rows.size()) + " epochs from " +
                                            clockText(rows.front().time) + " GPST");
}

Figure skyFigure(const PlotArgs& a) {
  gnss::NavigationData nav;
  for (const std::string& n : a.nav) gnss::readRinexNav(n, nav);
  const gnss::EphemerisStore store(nav);
  if (store.size() == 0) throw gnss::InputError(a.nav.front(), 0, "no usable broadcast ephemeris");
  gnss::RinexObsReader rover(a.rover);
  const std::vector<io::plot::SkyTrack> tracks = io::plot::skyTracks(rover, store, a.interval_s);
  if (tracks.empty()) throw gnss::InputError(a.rover, 0, "no epoch with a single-point position: no sky to plot");
  gnss::GpsTime first = tracks.front().points.front().time, last = first;
  for (const io::plot::SkyTrack& t : tracks) {
    if (t.points.front().time < first) first = t.points.front().time;
    if (last < t.points.back().time) last = t.points.back().time;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, ", %zu satellites, %s to %s GPST, every %g s", tracks.size(), clockText(first).c_str(),
                clockText(last).c_str() + 11, a.interval_s);
  return io::plot::skyFigure(tracks, fs::path(a.rover).filename().string() + buf);
}

Figure buildFigure(const PlotArgs& a) {
  if (a.kind == "errors")
    return errorsAgainst(allErrors(a.solutions, readTruthFile(a.truth, a.maxGap_s), a.truth), a.truth, a.limit_m);
  if (a.kind == "track") return trackFigure(a.solutions.front().path, a.originEcef_m);
  if (a.kind == "timeline") return timelineFigure(a.solutions.front().path);
  return skyFigure(a);
}

}  // namespace

void printPlotHelp() {
  std::printf(
      "usage: gssrtk plot errors   --sol A.pos[,label] [--sol B.pos[,label] ...] --truth T [--ylim M]\n"
      "       gssrtk plot track    --sol A.pos [--origin X,Y,Z]\n"
      "       gssrtk plot timeline --sol A.pos\n"
      "       gssrtk plot sky      --rover rover.obs --nav NAV [NAV ...] [--interval S]\n"
      "       common: [--out FIG.png] [--size WIDTHxHEIGHT]\n"
      "\n"
      "PNG figures (drawn by libgss_plot.so, MRPT/OpenCV):\n"
      "  errors    east, north and up error against GPST time, one panel each, every --sol overlaid in\n"
      "            its own colour, RMS in the legend; truth as for `gssrtk eval` (an 'x y z' point, a\n"
      "            gps_week,tow_s,x,y,z CSV, or a reference .pos: its fixed epochs)\n"
      "  track     horizontal track in metres east/north of --origin (default: the first epoch), drawn\n"
      "            to scale, points coloured by Q (Fix, Float, DGPS, Single)\n"
      "  timeline  satellites used and AR ratio against time, with a colour band of Q\n"
      "  sky       azimuth/elevation tracks of the satellites the rover observes (SPP position and\n"
      "            broadcast ephemerides, one epoch every --interval seconds), coloured by system\n"
      "\n"
      "Options:\n"
      "  --sol S.pos[,label]  solution (RTKLIB .pos, ours or rnx2rtkp's); label defaults to the file name\n"
      "  --truth T            reference for `errors`\n"
      "  --ylim M             errors: y axes fixed to +-M metres (default: fitted to the data)\n"
      "  --max-gap S          errors: do not interpolate truth across gaps > S seconds (default %.1f)\n"
      "  --origin X,Y,Z       track: ENU origin, ECEF metres\n"
      "  --interval S         sky: seconds between plotted epochs (default 10)\n"
      "  --out FIG.png        output (default <figure>.png); written under a temporary name, then renamed\n"
      "  --size WxH           image size in pixels (defaults: errors 1400x1000, track 1100x1100,\n"
      "                       timeline 1400x900, sky 1000x1100)\n"
      "\n"
      "Exit codes: 0 ok, 2 usage, 3 input error (unreadable file, empty solution, no epoch in common\n"
      "with the truth), 1 output error or plot library missing (set GSS_PLOT_PLUGIN).\n"
      "\n"
      "Examples:\n"
      "  gssrtk plot errors --sol fbkf.pos,FBKF --sol rtklib.pos,RTKLIB --truth truth.csv --out err.png\n"
      "  gssrtk plot track --sol fbkf.pos --out track.png\n"
      "  gssrtk plot timeline --sol fbkf.pos\n"
      "  gssrtk plot sky --rover rover.obs --nav base.nav --out sky.png\n",
      io::TruthTrajectory::kDefaultMaxGap_s);
}

int runPlot(const std::vector<std::string>& args) {
  try {
    const PlotArgs a = parsePlotArgs(args);
    if (a.help) {
      printPlotHelp();
      return kExitOk;
    }
    Figure fig = buildFigure(a);
    if (a.width_px > 0) fig.width_px = a.width_px, fig.height_px = a.height_px;
    plotPlugin().writePng(fig, a.out);
    std::printf("gssrtk plot: wrote %s (%dx%d px)\n", a.out.c_str(), fig.width_px, fig.height_px);
    return kExitOk;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gssrtk plot: %s\n", e.what());
    return kExitUsage;
  } catch (const gnss::InputError& e) {
    std::fprintf(stderr, "gssrtk plot: %s\n", e.what());
    return kExitInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gssrtk plot: %s\n", e.what());
    return 1;
  }
}

std::vector<std::string> writeDemoPlots(const std::vector<LabelledPos>& solutions, const io::TruthTrajectory& truth,
                                        const std::string& trackPos, const std::string& dir, std::string& note) {
  std::vector<std::string> written;
  try {
    const io::plot::PlotPluginApi& plot = plotPlugin();
    const std::string errors = (fs::path(dir) / "errors.png").string();
    const std::vector<io::plot::LabelledErrors> all = allErrors(solutions, truth, "truth.csv");
    plot.writePng(errorsAgainst(all, "simulated truth (truth.csv)", typicalLimit_m(all)), errors);
    written.push_back(errors);
    const std::string track = (fs::path(dir) / "track.png").string();
    plot.writePng(trackFigure(trackPos, std::nullopt), track);
    written.push_back(track);
  } catch (const std::exception& e) {
    note = e.what();
  }
  return written;
}

}  // namespace gss::app
