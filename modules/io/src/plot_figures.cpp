#include "gss/io/plot_figures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/median.h"
#include "gss/gnss/spp.h"

namespace gss::io::plot {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSecondsPerDay = 86400.0;
constexpr double kGapFactor = 1.5;  // a step longer than 1.5 x the usual one is an outage

/** GPST day start of `t`: GPST seconds since 1980-01-06 00:00 are whole days at midnight. */
gnss::GpsTime dayStart(const gnss::GpsTime& t) {
  const int64_t s = t.wholeSeconds();
  return gnss::GpsTime::fromSeconds(s - s % int64_t(kSecondsPerDay));
}

/** x of a time axis: seconds since the GPST midnight before `origin` (printed as time of day). */
double timeOfDay_s(const gnss::GpsTime& t, const gnss::GpsTime& origin) { return t - dayStart(origin); }

double medianStep(std::vector<double> steps) {
  if (steps.empty()) return 1.0;
  const double m = gnss::medianInPlace(steps);
  return m > 0 ? m : 1.0;
}

/** Tells where a time series has an outage: a step longer than maxStep_s from the previous time. */
class GapDetector {
 public:
  explicit GapDetector(double maxStep_s) : maxStep_s_(maxStep_s) {}
  bool gapBefore(double t_s) {
    const bool gap = last_s_ && t_s - *last_s_ > maxStep_s_;
    last_s_ = t_s;
    return gap;
  }

 private:
  double maxStep_s_;
  std::optional<double> last_s_;
};

/** Appends (x, y), after a NaN point (a break in the line) when `gap`. */
void appendPoint(Series& s, double x, double y, bool gap) {
  if (gap && !s.x.empty()) {
    s.x.push_back(kNaN);
    s.y.push_back(kNaN);
  }
  s.x.push_back(x);
  s.y.push_back(y);
}

Axis timeAxis() {
  Axis a;
  a.label = "time of day, GPST";
  a.kind = AxisKind::ClockTime;
  return a;
}

std::string percentText(std::size_t n, std::size_t total) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%zu (%.1f %%)", n, total ? 100.0 * double(n) / double(total) : 0.0);
  return buf;
}

double solutionStep(const std::vector<SolutionEpoch>& sol) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < sol.size(); ++i) steps.push_back(sol[i].time - sol[i - 1].time);
  return medianStep(steps);
}

std::vector<int> qualitiesPresent(const std::vector<SolutionEpoch>& sol) {
  std::vector<int> qs;
  for (const SolutionEpoch& e : sol)
    if (std::find(qs.begin(), qs.end(), e.quality) == qs.end()) qs.push_back(e.quality);
  std::sort(qs.begin(), qs.end());
  return qs;
}

Colour systemColour(gnss::GnssSystem sys) {
  switch (sys) {
    case gnss::GnssSystem::GPS: return {31, 119, 180};
    case gnss::GnssSystem::GLONASS: return {214, 39, 40};
    case gnss::GnssSystem::Galileo: return {44, 160, 44};
    case gnss::GnssSystem::BeiDou: return {255, 127, 14};
    case gnss::GnssSystem::QZSS: return {148, 103, 189};
    case gnss::GnssSystem::SBAS: return {127, 127, 127};
    case gnss::GnssSystem::IRNSS: return {140, 86, 75};
  }
  return {0, 0, 0};
}

}  // namespace

Colour seriesColour(std::size_t index) {
  static constexpr std::array<Colour, 10> kTab10 = {{{31, 119, 180},
                                                     {255, 127, 14},
                                                     {44, 160, 44},
                                                     {214, 39, 40},
                                                     {148, 103, 189},
                                                     {140, 86, 75},
                                                     {227, 119, 194},
                                                     {127, 127, 127},
                                                     {188, 189, 34},
                                                     {23, 190, 207}}};
  return kTab10[index % kTab10.size()];
}

Colour qualityColour(int q) {
  switch (q) {
    case 1: return {0, 170, 0};     // fix
    case 2: return {255, 150, 0};   // float
    case 3: return {200, 0, 200};   // SBAS
    case 4: return {0, 90, 255};    // DGPS
    case 5: return {220, 0, 0};     // single
    case 6: return {0, 180, 180};   // PPP
    default: return {120, 120, 120};
  }
}

const char* qualityName(int q) {
  switch (q) {
    case 1: return "Fix";
    case 2: return "Float";
    case 3: return "SBAS";
    case 4: return "DGPS";
    case 5: return "Single";
    case 6: return "PPP";
    default: return "Q other";
  }
}

Figure errorsFigure(const std::vector<LabelledErrors>& solutions, const std::string& subtitle,
                    std::optional<double> limit_m) {
  Figure f;
  f.width_px = 1400;
  f.height_px = 1000;
  f.title = "Position error against time (solution - reference, local ENU)";
  f.subtitle = subtitle;
  f.sharedX = true;
  static const char* kNames[3] = {"east error [m]", "north error [m]", "up error [m]"};
  std::optional<gnss::GpsTime> origin;  // the earliest epoch of all: one time axis for every solution
  for (const LabelledErrors& sol : solutions)
    if (!sol.errors.empty() && (!origin || sol.errors.front().time < *origin)) origin = sol.errors.front().time;
  for (int axis = 0; axis < 3; ++axis) {
    Panel p;
    p.x = timeAxis();
    p.y.label = kNames[axis];
    if (limit_m) p.y.range = Interval{-*limit_m, *limit_m};
    for (std::size_t i = 0; i < solutions.size(); ++i) {
      const LabelledErrors& sol = solutions[i];
      if (sol.errors.empty()) continue;
      std::vector<double> steps;
      for (std::size_t k = 1; k < sol.errors.size(); ++k) steps.push_back(sol.errors[k].time - sol.errors[k - 1].time);
      GapDetector gaps(kGapFactor * medianStep(steps));
      Series s;
      s.label = sol.label;
      s.colour = seriesColour(i);
      s.lineWidth_px = 1.6;
      for (const EpochError& e : sol.errors) {
        const double x = timeOfDay_s(e.time, *origin);
        appendPoint(s, x, e.enu_m[axis], gaps.gapBefore(x));
      }
      p.series.push_back(std::move(s));
    }
    f.panels.push_back(std::move(p));
  }
  return f;
}

Figure trackFigure(const std::vector<SolutionEpoch>& solution, const Eigen::Vector3d& originEcef_m,
                   const std::string& subtitle) {
  Figure f;
  f.width_px = 1100;
  f.height_px = 1100;
  f.title = "Horizontal track (local ENU), coloured by solution quality";
  f.subtitle = subtitle;
  Panel p;
  p.x.label = "east [m]";
  p.y.label = "north [m]";
  p.equalScale = true;
  const Eigen::Matrix3d R = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(originEcef_m));
  GapDetector gaps(kGapFactor * solutionStep(solution));
  Series path;
  path.colour = {170, 170, 170};
  path.lineWidth_px = 1.0;
  std::map<int, Series> byQuality;
  for (const SolutionEpoch& e : solution) {
    const Eigen::Vector3d enu = R * (e.position_m - originEcef_m);
    appendPoint(path, enu.x(), enu.y(), gaps.gapBefore(e.time - solution.front().time));
    Series& s = byQuality[e.quality];
    s.x.push_back(enu.x());
    s.y.push_back(enu.y());
  }
  // Height from the track's shape (the map is drawn to scale): plot area about as tall as the
  // track relative to the 1050 px wide area, within 500..1100 px, plus ~200 px of title and labels.
  const std::optional<Interval> ex = finiteRange(path.x), ny = finiteRange(path.y);
  if (ex && ny) {
    const double aspect = (ny->span() + 2.0) / (ex->span() + 2.0);
    f.width_px = 1200;
    f.height_px = 200 + int(std::clamp(1050.0 * aspect, 500.0, 1100.0));
  }
  p.series.push_back(std::move(path));
  for (auto& [q, s] : byQuality) {
    s.label = std::string(qualityName(q)) + " " + percentText(s.x.size(), solution.size());
    s.colour = qualityColour(q);
    s.line = false;
    s.dotRadius_px = 3.0;
    p.series.push_back(std::move(s));
  }
  f.panels.push_back(std::move(p));
  return f;
}

Figure timelineFigure(const std::vector<SolutionEpoch>& solution, const std::string& subtitle) {
  Figure f;
  f.width_px = 1400;
  f.height_px = 900;
  f.title = "Satellites, ratio and solution quality against time";
  f.subtitle = subtitle;
  f.sharedX = true;
  const double step = solutionStep(solution);
  GapDetector gaps(kGapFactor * step);
  const gnss::GpsTime origin = solution.empty() ? gnss::GpsTime() : solution.front().time;

  Panel sats, ratio, quality;
  sats.x = ratio.x = quality.x = timeAxis();
  sats.y.label = "satellites";
  sats.y.minTickStep = 1.0;
  ratio.y.label = "ratio";
  ratio.y.includeZero = true;
  quality.y.label = "Q";
  quality.y.showTicks = false;
  quality.y.range = Interval{0, 1};
  quality.heightWeight = 0.22;
  Series ns, rt;
  ns.label = "satellites used";
  ns.colour = {31, 119, 180};
  rt.label = "AR ratio";
  rt.colour = {148, 103, 189};
  ns.lineWidth_px = rt.lineWidth_px = 1.6;
  for (const SolutionEpoch& e : solution) {
    const double x = timeOfDay_s(e.time, origin);
    const bool gap = gaps.gapBefore(x);
    if (!gap && !ns.y.empty() && ns.y.back() != e.numSatellites) appendPoint(ns, x, ns.y.back(), false);  // a stair
    appendPoint(ns, x, e.numSatellites, gap);
    appendPoint(rt, x, e.ratio, gap);
    // One band per run of equal Q; an outage ends the run.
    const double x0 = x - 0.5 * step, x1 = x + 0.5 * step;
    const bool extend = !quality.bands.empty() && quality.bands.back().x1 >= x0 - 1e-6 &&
                        quality.bands.back().colour.r == qualityColour(e.quality).r &&
                        quality.bands.back().colour.g == qualityColour(e.quality).g &&
                        quality.bands.back().colour.b == qualityColour(e.quality).b;
    if (extend) quality.bands.back().x1 = x1;
    else quality.bands.push_back({x0, x1, qualityColour(e.quality)});
  }
  if (const std::optional<Interval> r = finiteRange(ns.y)) sats.y.range = Interval{std::max(0.0, r->lo - 1), r->hi + 1};
  sats.series.push_back(std::move(ns));
  ratio.series.push_back(std::move(rt));
  f.panels = {std::move(sats), std::move(ratio), std::move(quality)};
  std::map<int, std::size_t> counts;
  for (const SolutionEpoch& e : solution) ++counts[e.quality];
  for (int q : qualitiesPresent(solution))
    f.extraLegend.push_back({std::string(qualityName(q)) + " " + percentText(counts[q], solution.size()), qualityColour(q)});
  return f;
}

std::vector<SkyTrack> skyTracks(gnss::EpochSource& rover, const gnss::EphemerisStore& ephemerides, double interval_s) {
  std::vector<SkyTrack> tracks;
  std::map<gnss::SatId, std::size_t> index;
  gnss::SppSolver solver;
  gnss::ObservationEpoch epoch;
  Eigen::Vector3d guess = Eigen::Vector3d::Zero();
  std::optional<gnss::GpsTime> last;
  while (rover.next(epoch)) {
    if (epoch.flag != gnss::EpochFlag::Ok && epoch.flag != gnss::EpochFlag::PowerFailure) continue;
    if (last && epoch.time - *last < interval_s - 1e-6) continue;
    const gnss::SppSolution* sol = &solver.solve(epoch, ephemerides, guess);
    if (sol->status == gnss::SppStatus::NotConverged && !guess.isZero())
      sol = &solver.solve(epoch, ephemerides, Eigen::Vector3d::Zero());
    if (!sol->ok()) continue;
    last = epoch.time;
    guess = sol->position_m;
    for (const gnss::SppSatelliteResult& s : sol->satellites) {
      if (!(s.el_rad > 0.0)) continue;
      auto [it, added] = index.emplace(s.sat, tracks.size());
      if (added) tracks.push_back({s.sat, {}});
      tracks[it->second].points.push_back({epoch.time, s.az_rad / gnss::kDegToRad, s.el_rad / gnss::kDegToRad});
    }
  }
  std::sort(tracks.begin(), tracks.end(), [](const SkyTrack& a, const SkyTrack& b) { return a.sat < b.sat; });
  return tracks;
}

Figure skyFigure(const std::vector<SkyTrack>& tracks, const std::string& subtitle) {
  Figure f;
  f.width_px = 1000;
  f.height_px = 1100;
  f.title = "Sky plot of the rover (azimuth / elevation)";
  f.subtitle = subtitle;
  Panel p;
  p.kind = PanelKind::Sky;
  std::vector<double> steps;
  for (const SkyTrack& t : tracks)
    for (std::size_t i = 1; i < t.points.size(); ++i) steps.push_back(t.points[i].time - t.points[i - 1].time);
  const double maxStep = 3.0 * medianStep(steps);  // decimated epochs: allow a skipped one or two
  std::map<gnss::GnssSystem, Series> ends;         // one labelled series of end dots per system
  for (const SkyTrack& t : tracks) {
    if (t.points.empty()) continue;
    Series s;
    s.colour = systemColour(t.sat.sys);
    s.lineWidth_px = 2.0;
    GapDetector gaps(maxStep);
    for (const SkyPoint& q : t.points) appendPoint(s, q.az_deg, q.el_deg, gaps.gapBefore(q.time - t.points.front().time));
    p.series.push_back(std::move(s));
    Series& end = ends[t.sat.sys];
    end.x.push_back(t.points.back().az_deg);
    end.y.push_back(t.points.back().el_deg);
    p.labels.push_back({t.points.back().az_deg, t.points.back().el_deg, t.sat.toString(), systemColour(t.sat.sys)});
  }
  for (auto& [sys, s] : ends) {
    s.label = std::string(gnss::systemName(sys)) + " (" + std::to_string(s.x.size()) + ")";
    s.colour = systemColour(sys);
    s.line = false;
    s.dotRadius_px = 5.0;
    p.series.push_back(std::move(s));
  }
  f.panels.push_back(std::move(p));
  return f;
}

}  // namespace gss::io::plot
