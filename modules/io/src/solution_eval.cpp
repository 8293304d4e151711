#include "gss/io/solution_eval.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "gss/gnss/constants.h"
#include "gss/gnss/error.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/median.h"

namespace gss::io {

namespace {

constexpr double kTimeTolerance_s = 1e-3;  // .pos files print milliseconds

/** Splits on blanks, tabs and commas. */
void splitFields(const std::string& line, std::vector<std::string>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (std::isspace(static_cast<unsigned char>(line[i])) || line[i] == ',')) ++i;
    std::size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j])) && line[j] != ',') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
}

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(v);
}

bool parseInt(const std::string& s, int& v) {
  double d = 0;
  if (!parseDouble(s, d) || d != std::floor(d) || std::fabs(d) > 1e9) return false;
  v = int(d);
  return true;
}

bool isBlankOrComment(const std::string& line, char comment) {
  for (char c : line) {
    if (c == comment) return true;
    if (!std::isspace(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

/** Layout of a .pos file, from its caption line. */
struct PosLayout {
  enum class Clock { Gpst, Utc, Jst } clock = Clock::Gpst;
  enum class Coords { Ecef, LlhDeg } coords = Coords::Ecef;
};

/** Reads the column caption ("%  GPST  x-ecef(m) ..."); other comment lines are ignored. */
void readCaption(const std::string& line, const gnss::LineReader& in, PosLayout& layout) {
  const auto has = [&](const char* s) { return line.find(s) != std::string::npos; };
  const bool caption = has("x-ecef") || has("latitude") || has("e-baseline") || has("e-enu");
  if (!caption) return;
  if (has("GPST")) layout.clock = PosLayout::Clock::Gpst;
  else if (has("UTC")) layout.clock = PosLayout::Clock::Utc;
  else if (has("JST")) layout.clock = PosLayout::Clock::Jst;
  else throw gnss::InputError(in.fileName(), in.lineNumber(), "unknown time system in the column caption");
  if (has("x-ecef")) layout.coords = PosLayout::Coords::Ecef;
  else if (has("latitude(deg)")) layout.coords = PosLayout::Coords::LlhDeg;
  else if (has("latitude"))
    throw gnss::InputError(in.fileName(), in.lineNumber(), "deg/min/sec latitude not supported (write degrees)");
  else
    throw gnss::InputError(in.fileName(), in.lineNumber(),
                           "ENU baseline solutions not supported (write ECEF x/y/z or latitude/longitude/height)");
}

/** "yyyy/mm/dd" and "hh:mm:ss.sss" -> calendar time; false when malformed. */
bool parseCalendar(const std::string& date, const std::string& clock, gnss::CalendarTime& c) {
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, used = 0;
  double s = 0;
  if (std::sscanf(date.c_str(), "%d/%d/%d%n", &y, &mo, &d, &used) != 3 || std::size_t(used) != date.size())
    return false;
  if (std::sscanf(clock.c_str(), "%d:%d:%lf%n", &h, &mi, &s, &used) != 3 || std::size_t(used) != clock.size())
    return false;
  if (y < 1980 || y > 2200 || mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 ||
      !(s >= 0.0 && s < 61.0))
    return false;
  c = {y, mo, d, h, mi, s};
  return true;
}

SolutionEpoch parsePosRow(const std::vector<std::string>& f, const PosLayout& layout, const gnss::LineReader& in) {
  const auto fail = [&](const std::string& problem) { throw gnss::InputError(in.fileName(), in.lineNumber(), problem); };
  SolutionEpoch e;
  std::size_t k = 0;  // first position field
  if (f.empty()) fail("empty solution line");
  if (f[0].find('/') != std::string::npos) {
    gnss::CalendarTime c;
    if (f.size() < 2 || !parseCalendar(f[0], f[1], c)) fail("bad time '" + f[0] + (f.size() > 1 ? " " + f[1] : "") + "'");
    if (layout.clock == PosLayout::Clock::Gpst) e.time = gnss::GpsTime::fromCalendar(c);
    else {
      if (layout.clock == PosLayout::Clock::Jst) c = (gnss::GpsTime::fromCalendar(c) - 9 * 3600.0).toCalendar();
      e.time = gnss::utcToGpst(c);
    }
    k = 2;
  } else {
    int week = 0;
    double tow = 0;
    if (f.size() < 2 || !parseInt(f[0], week) || !parseDouble(f[1], tow) || week < 0 || week > 10000 || tow < 0 ||
        tow >= gnss::kSecondsPerWeek + 1.0)
      fail("bad time: expected 'week tow' or 'yyyy/mm/dd hh:mm:ss.sss'");
    if (layout.clock != PosLayout::Clock::Gpst) fail("week/tow time tags must be GPST");
    e.time = gnss::GpsTime::fromWeekTow(week, tow);
    k = 2;
  }
  if (f.size() < k + 4) fail("expected 3 position columns and Q after the time");
  double v[3];
  for (int i = 0; i < 3; ++i)
    if (!parseDouble(f[k + std::size_t(i)], v[i])) fail("bad number '" + f[k + std::size_t(i)] + "'");
  if (!parseInt(f[k + 3], e.quality) || e.quality < 0 || e.quality > 6) fail("bad quality flag Q '" + f[k + 3] + "'");
  if (f.size() > k + 4 && (!parseInt(f[k + 4], e.numSatellites) || e.numSatellites < 0))
    fail("bad number of satellites '" + f[k + 4] + "'");
  // Columns after ns: sdx sdy sdz sdxy sdyz sdzx age ratio (the ratio is field k + 12).
  if (f.size() > k + 12 && (!parseDouble(f[k + 12], e.ratio) || e.ratio < 0)) fail("bad ratio '" + f[k + 12] + "'");
  if (layout.coords == PosLayout::Coords::LlhDeg) {
    if (std::fabs(v[0]) > 90.0 || std::fabs(v[1]) > 360.0) fail("latitude/longitude out of range");
    e.position_m = gnss::geodeticToEcef({v[0] * gnss::kDegToRad, v[1] * gnss::kDegToRad, v[2]});
  } else {
    e.position_m = {v[0], v[1], v[2]};
    // A point near the Earth's surface (-1000 km .. +600 km): catches latitude/longitude read as x/y/z.
    const double r = e.position_m.norm();
    if (r < 5.4e6 || r > 7.0e6) fail("position is not an ECEF point near the Earth (|r| = " + std::to_string(r) + " m)");
  }
  return e;
}

/** Connected runs of samples: [begin, end) index ranges with no step longer than maxGap. */
template <typename Samples, typename Fn>
void forEachRun(const Samples& s, double maxGap_s, Fn&& fn) {
  std::size_t begin = 0;
  for (std::size_t i = 1; i <= s.size(); ++i)
    if (i == s.size() || s[i].time - s[i - 1].time > maxGap_s) {
      if (i > begin) fn(begin, i);
      begin = i;
    }
}

/** Index k of the grid instant k * interval nearest to t. */
long long gridIndex(const gnss::GpsTime& t, double interval_s) {
  return std::llround((double(t.wholeSeconds()) + t.fraction()) / interval_s);
}

/** Number of grid instants k * interval in [a, b] (1 ms tolerance on both ends). */
std::size_t gridCount(const gnss::GpsTime& a, const gnss::GpsTime& b, double interval_s) {
  const double ta = double(a.wholeSeconds()) + a.fraction(), tb = double(b.wholeSeconds()) + b.fraction();
  const long long k0 = (long long)std::ceil((ta - kTimeTolerance_s) / interval_s);
  const long long k1 = (long long)std::floor((tb + kTimeTolerance_s) / interval_s);
  return k1 >= k0 ? std::size_t(k1 - k0 + 1) : 0;
}

double medianSolutionStep_s(std::vector<SolutionEpoch> sol) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < sol.size(); ++i) {
    const double dt = sol[i].time - sol[i - 1].time;
    if (dt > kTimeTolerance_s) steps.push_back(dt);
  }
  if (steps.empty()) return 0.0;
  return std::round(gnss::medianInPlace(steps) * 1e3) / 1e3;  // to the printed millisecond
}

ClassStats classStats(std::vector<double>& h, std::vector<double>& v, std::vector<double>& s) {
  ClassStats c;
  c.epochs = h.size();
  c.horizontal = errorStats(h);
  c.vertical = errorStats(v);
  c.spatial = errorStats(s);
  return c;
}

}  // namespace

// ---- .pos reader ---------------------------------------------------------------------------------

std::vector<SolutionEpoch> readPos(gnss::LineReader& in) {
  std::vector<SolutionEpoch> out;
  PosLayout layout;
  std::string line;
  std::vector<std::string> fields;
  while (in.getLine(line)) {
    if (!line.empty() && line[0] == '%') {
      readCaption(line, in, layout);
      continue;
    }
    if (isBlankOrComment(line, '%')) continue;
    splitFields(line, fields);
    out.push_back(parsePosRow(fields, layout, in));
  }
  return out;
}

std::vector<SolutionEpoch> readPosFile(const std::string& path) {
  gnss::FileLineReader in(path);
  return readPos(in);
}

// ---- truth ---------------------------------------------------------------------------------------

TruthTrajectory TruthTrajectory::fromPoint(const Eigen::Vector3d& ecef_m) {
  TruthTrajectory t;
  t.static_ = true;
  t.samples_.push_back({gnss::GpsTime(), ecef_m});
  return t;
}

TruthTrajectory TruthTrajectory::fromFile(const std::string& path, double maxGap_s) {
  gnss::FileLineReader in(path);
  return fromLines(in, maxGap_s);
}

TruthTrajectory TruthTrajectory::fromLines(gnss::LineReader& in, double maxGap_s) {
  if (!(maxGap_s > 0)) throw gnss::InputError(in.fileName(), 0, "maximum truth gap must be > 0");
  TruthTrajectory t;
  t.maxGap_s_ = maxGap_s;
  std::string line;
  std::vector<std::string> f;
  bool firstData = true;
  std::size_t columns = 0;
  while (in.getLine(line)) {
    if (isBlankOrComment(line, '#')) continue;
    splitFields(line, f);
    if (f.empty()) continue;  // a line of separators only
    const auto fail = [&](const std::string& problem) { throw gnss::InputError(in.fileName(), in.lineNumber(), problem); };
    if (firstData && std::isalpha(static_cast<unsigned char>(f[0][0]))) {  // caption "gps_week,tow_s,x,y,z"
      firstData = false;
      continue;
    }
    firstData = false;
    if (columns == 0) {
      if (f.size() != 3 && f.size() != 5) fail("expected 'x y z' (static) or 'gps_week,tow_s,x,y,z' columns");
      columns = f.size();
    } else if (f.size() != columns || columns == 3) {
      fail(columns == 3 ? "a static truth has one 'x y z' line" : "expected 5 columns gps_week,tow_s,x,y,z");
    }
    double v[5];
    for (std::size_t i = 0; i < columns; ++i)
      if (!parseDouble(f[i], v[i])) fail("bad number '" + f[i] + "'");
    Sample s;
    if (columns == 3) {
      s.position_m = {v[0], v[1], v[2]};
    } else {
      if (v[0] != std::floor(v[0]) || v[0] < 0 || v[0] > 10000 || v[1] < 0 || v[1] > gnss::kSecondsPerWeek + 1.0)
        fail("bad gps_week/tow_s");
      s.time = gnss::GpsTime::fromWeekTow(int(v[0]), v[1]);
      s.position_m = {v[2], v[3], v[4]};
      if (!t.samples_.empty() && !(s.time > t.samples_.back().time)) fail("truth times must strictly increase");
    }
    const double r = s.position_m.norm();
    if (r < 5.4e6 || r > 7.0e6) fail("truth is not an ECEF point near the Earth (|r| = " + std::to_string(r) + " m)");
    t.samples_.push_back(s);
  }
  if (t.samples_.empty()) throw gnss::InputError(in.fileName(), in.lineNumber(), "no truth in the file");
  t.static_ = columns == 3;
  return t;
}

TruthTrajectory TruthTrajectory::fromSeries(const std::vector<std::pair<gnss::GpsTime, Eigen::Vector3d>>& samples,
                                            const std::string& source, double maxGap_s) {
  if (!(maxGap_s > 0)) throw gnss::InputError(source, 0, "maximum truth gap must be > 0");
  if (samples.empty()) throw gnss::InputError(source, 0, "no truth samples");
  TruthTrajectory t;
  t.maxGap_s_ = maxGap_s;
  for (const auto& [time, p] : samples) {
    if (!t.samples_.empty() && !(time > t.samples_.back().time))
      throw gnss::InputError(source, 0, "truth times must strictly increase (at " + time.toString() + ")");
    const double r = p.norm();
    if (!(r >= 5.4e6 && r <= 7.0e6))
      throw gnss::InputError(source, 0, "truth is not an ECEF point near the Earth (at " + time.toString() + ")");
    t.samples_.push_back({time, p});
  }
  return t;
}

bool TruthTrajectory::positionAt(const gnss::GpsTime& t, Eigen::Vector3d& ecef_m) const {
  if (samples_.empty()) return false;
  if (static_) {
    ecef_m = samples_.front().position_m;
    return true;
  }
  if (t < samples_.front().time - kTimeTolerance_s || t > samples_.back().time + kTimeTolerance_s) return false;
  const auto hi = std::upper_bound(samples_.begin(), samples_.end(), t,
                                   [](const gnss::GpsTime& x, const Sample& s) { return x < s.time; });
  if (hi == samples_.begin()) {  // within the tolerance before the first sample
    ecef_m = hi->position_m;
    return true;
  }
  const auto lo = hi - 1;  // lo->time <= t < hi->time
  if (hi == samples_.end()) {  // on or within the tolerance after the last sample
    ecef_m = lo->position_m;
    return true;
  }
  const double span_s = hi->time - lo->time;
  if (span_s > maxGap_s_) {  // inside a gap: only the sample ends count
    if (t - lo->time <= kTimeTolerance_s) ecef_m = lo->position_m;
    else if (hi->time - t <= kTimeTolerance_s) ecef_m = hi->position_m;
    else return false;
    return true;
  }
  const double w = (t - lo->time) / span_s;  // p(t) = p_lo + w (p_hi - p_lo)
  ecef_m = lo->position_m + w * (hi->position_m - lo->position_m);
  return true;
}

std::size_t TruthTrajectory::countGridEpochs(double interval_s, const gnss::GpsTime& from, const gnss::GpsTime& to) const {
  if (!(interval_s > 0) || to < from) return 0;
  if (static_) return gridCount(from, to, interval_s);
  std::size_t n = 0;
  forEachRun(samples_, maxGap_s_, [&](std::size_t b, std::size_t e) {
    const gnss::GpsTime a = std::max(samples_[b].time, from), z = std::min(samples_[e - 1].time, to);
    if (!(z < a)) n += gridCount(a, z, interval_s);
  });
  return n;
}

double TruthTrajectory::medianStep_s() const {
  if (static_ || samples_.size() < 2) return 0.0;
  std::vector<double> steps;
  steps.reserve(samples_.size() - 1);
  for (std::size_t i = 1; i < samples_.size(); ++i) steps.push_back(samples_[i].time - samples_[i - 1].time);
  return gnss::medianInPlace(steps);
}

gnss::GpsTime TruthTrajectory::firstTime() const { return samples_.empty() ? gnss::GpsTime() : samples_.front().time; }
gnss::GpsTime TruthTrajectory::lastTime() const { return samples_.empty() ? gnss::GpsTime() : samples_.back().time; }

// ---- statistics ----------------------------------------------------------------------------------

ErrorStats errorStats(std::vector<double>& m) {
  ErrorStats s;
  s.count = m.size();
  if (m.empty()) return s;
  std::sort(m.begin(), m.end());
  double sum2 = 0;
  for (double x : m) sum2 += x * x;
  s.rms_m = std::sqrt(sum2 / double(m.size()));
  const auto rank = [&](double p) { return m[std::size_t(std::max(1.0, std::ceil(p * double(m.size())))) - 1]; };
  s.median_m = rank(0.5);
  s.p95_m = rank(0.95);
  s.max_m = m.back();
  return s;
}

SolutionEvaluator::SolutionEvaluator(const TruthTrajectory& truth, EvalSettings settings)
    : truth_(truth), settings_(std::move(settings)) {}

SolutionStats SolutionEvaluator::evaluate(const std::vector<SolutionEpoch>& solution,
                                          std::vector<EpochError>* perEpoch) const {
  std::vector<SolutionEpoch> sol(solution);
  std::stable_sort(sol.begin(), sol.end(), [](const SolutionEpoch& a, const SolutionEpoch& b) { return a.time < b.time; });
  SolutionStats st;
  st.solutionEpochs = sol.size();
  st.interval_s = settings_.interval_s > 0 ? settings_.interval_s : medianSolutionStep_s(sol);
  if (!(st.interval_s > 0)) st.interval_s = truth_.medianStep_s() > 0 ? truth_.medianStep_s() : 1.0;

  // Reference span: the truth's (time series) or the solution's (static), cut by the settings.
  gnss::GpsTime from = truth_.isStatic() ? (sol.empty() ? gnss::GpsTime() : sol.front().time) : truth_.firstTime();
  gnss::GpsTime to = truth_.isStatic() ? (sol.empty() ? gnss::GpsTime() : sol.back().time) : truth_.lastTime();
  if (settings_.spanStart) from = truth_.isStatic() ? *settings_.spanStart : std::max(from, *settings_.spanStart);
  if (settings_.spanEnd) to = truth_.isStatic() ? *settings_.spanEnd : std::min(to, *settings_.spanEnd);
  const bool haveSpan = !truth_.isStatic() || !sol.empty() || (settings_.spanStart && settings_.spanEnd);
  if (haveSpan) st.referenceEpochs = truth_.countGridEpochs(st.interval_s, from, to);

  std::vector<double> h[3], v[3], s[3];  // all, fixed, float
  std::vector<long long> slotsAll, slotsFixed;
  if (perEpoch) perEpoch->clear();
  for (const SolutionEpoch& e : sol) {
    Eigen::Vector3d truthPos;
    if (e.time < from - kTimeTolerance_s || e.time > to + kTimeTolerance_s || !truth_.positionAt(e.time, truthPos))
      continue;
    ++st.evaluatedEpochs;
    const Eigen::Vector3d enu = gnss::ecefToEnu(e.position_m, truthPos);
    if (perEpoch) perEpoch->push_back({e.time, e.quality, enu});
    const double eh = std::hypot(enu[0], enu[1]), ev = std::fabs(enu[2]), e3 = enu.norm();
    const long long slot = gridIndex(e.time, st.interval_s);
    slotsAll.push_back(slot);
    const int cls = e.quality == 1 ? 1 : e.quality == 2 ? 2 : 0;
    const auto add = [&](int c) { h[c].push_back(eh), v[c].push_back(ev), s[c].push_back(e3); };
    add(0);
    if (cls != 0) add(cls);
    if (cls == 1) {
      slotsFixed.push_back(slot);
      if (e3 > settings_.wrongFixThreshold_m) ++st.wrongFixes;
    }
  }
  const auto distinct = [](std::vector<long long>& x) {
    std::sort(x.begin(), x.end());
    return std::size_t(std::unique(x.begin(), x.end()) - x.begin());
  };
  // A solution at an instant the grid count does not hold (off-grid rows) never lifts a rate above 1.
  st.epochsWithSolution = std::min(distinct(slotsAll), st.referenceEpochs);
  st.fixedEpochs = std::min(distinct(slotsFixed), st.referenceEpochs);
  st.all = classStats(h[0], v[0], s[0]);
  st.fixed = classStats(h[1], v[1], s[1]);
  st.floating = classStats(h[2], v[2], s[2]);
  return st;
}

std::string formatOrDash(double value, int decimals, bool valid) {
  if (!valid || !std::isfinite(value)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

}  // namespace gss::io
