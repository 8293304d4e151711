// gssrtk eval: reads a solution and a truth, runs gss::io::SolutionEvaluator, prints a table or
// JSON and optionally the per-epoch errors. No statistics here: they live in modules/io.
#include "cmd_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "cli_args.h"
#include "gss/gnss/error.h"
#include "gss/gnss/line_reader.h"
#include "gss/io/nmea_reader.h"
#include "gss/io/solution_eval.h"
#include "json_writer.h"

namespace gss::app {

namespace {

struct EvalArgs {
  bool help = false, json = false;
  std::string solution, truth, perEpoch;
  double maxGap_s = io::TruthTrajectory::kDefaultMaxGap_s;
  io::EvalSettings settings;
};

EvalArgs parseEvalArgs(const std::vector<std::string>& args) {
  EvalArgs a;
  for (OptionReader opt(args); opt.next();) {
    const std::string& arg = opt.name();
    if (arg == "--help" || arg == "-h") { a.help = true; continue; }
    if (arg == "--json") { a.json = true; continue; }
    const auto positive = [&](const char* what) {
      const double v = parseNumber(opt.value(), what);
      if (!(v > 0)) throw UsageError(std::string(what) + " must be > 0");
      return v;
    };
    if (arg == "--sol") a.solution = opt.value();
    else if (arg == "--truth") a.truth = opt.value();
    else if (arg == "--per-epoch") a.perEpoch = opt.value();
    else if (arg == "--max-gap") a.maxGap_s = positive("--max-gap");
    else if (arg == "--wrong-fix") a.settings.wrongFixThreshold_m = positive("--wrong-fix");
    else if (arg == "--interval") a.settings.interval_s = positive("--interval");
    else throw UsageError("unknown option '" + arg + "' (see gssrtk eval --help)");
  }
  if (a.help) return a;
  if (a.solution.empty()) throw UsageError("--sol S.pos is required");
  if (a.truth.empty()) throw UsageError("--truth T is required");
  return a;
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/** Truth and how it was read (for the report). */
struct LoadedTruth {
  io::TruthTrajectory trajectory;
  std::string kind;  ///< "static", "series" or "pos"
};

/** A reference solution as truth: its fixed epochs (every epoch if none is fixed), in time order,
 *  handed to the time-series reader as `gps_week,tow_s,x,y,z` rows. */
LoadedTruth truthFromPos(const std::string& path, double maxGap_s) {
  std::vector<io::SolutionEpoch> rows = io::readPosFile(path);
  const bool anyFixed = std::any_of(rows.begin(), rows.end(), [](const io::SolutionEpoch& e) { return e.quality == 1; });
  if (anyFixed)
    rows.erase(std::remove_if(rows.begin(), rows.end(), [](const io::SolutionEpoch& e) { return e.quality != 1; }),
               rows.end());
  if (rows.empty()) throw gnss::InputError(path, 0, "no solution epochs to use as truth");
  std::stable_sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) { return x.time < y.time; });
  std::string csv;
  csv.reserve(rows.size() * 64);
  const io::SolutionEpoch* last = nullptr;
  for (const io::SolutionEpoch& e : rows) {
    if (last && !(last->time < e.time)) continue;  // duplicate time: the truth reader wants increasing times
    char line[160];
    std::snprintf(line, sizeof line, "%d,%.6f,%.4f,%.4f,%.4f\n", e.time.week(), e.time.tow_s(), e.position_m.x(),
                  e.position_m.y(), e.position_m.z());
    csv += line;
    last = &e;
  }
  gnss::MemoryLineReader in(csv.data(), csv.size(), path);
  return {io::TruthTrajectory::fromLines(in, maxGap_s), "pos"};
}

/** NMEA truth (gss/io/nmea_reader.h): the GGA fixes, heights = altitude + geoid separation; the
 *  date from RMC/ZDA or, before any, from `dateHint` (the solution's first epoch). */
LoadedTruth truthFromNmea(const std::string& path, double maxGap_s, const std::optional<gnss::GpsTime>& dateHint) {
  gnss::WarningCounter warnings;
  std::vector<io::NmeaFix> fixes = io::readNmeaFile(path, dateHint, warnings);
  if (warnings.total())
    std::fprintf(stderr, "gssrtk eval: %s: skipped NMEA lines:\n%s\n", path.c_str(), warnings.summary().c_str());
  std::stable_sort(fixes.begin(), fixes.end(), [](const io::NmeaFix& x, const io::NmeaFix& y) { return x.time < y.time; });
  std::vector<std::pair<gnss::GpsTime, Eigen::Vector3d>> samples;
  samples.reserve(fixes.size());
  for (const io::NmeaFix& f : fixes)
    if (samples.empty() || samples.back().first < f.time) samples.emplace_back(f.time, f.position_m);  // drop repeats
  return {io::TruthTrajectory::fromSeries(samples, path, maxGap_s), "nmea"};
}

LoadedTruth loadTruth(const EvalArgs& a, const std::optional<gnss::GpsTime>& dateHint) {
  if (endsWith(a.truth, ".pos")) return truthFromPos(a.truth, a.maxGap_s);
  if (io::looksLikeNmeaFile(a.truth)) return truthFromNmea(a.truth, a.maxGap_s, dateHint);
  io::TruthTrajectory t = io::TruthTrajectory::fromFile(a.truth, a.maxGap_s);
  const std::string kind = t.isStatic() ? "static" : "series";
  return {std::move(t), kind};
}

void writePerEpoch(const std::string& path, const std::vector<io::EpochError>& errors) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << "gps_week,tow_s,q,east_m,north_m,up_m,horizontal_m,vertical_m\n";
  char line[200];
  for (const io::EpochError& e : errors) {
    const Eigen::Vector3d& d = e.enu_m;
    std::snprintf(line, sizeof line, "%d,%.3f,%d,%.4f,%.4f,%.4f,%.4f,%.4f\n", e.time.week(), e.time.tow_s(),
                  e.quality, d.x(), d.y(), d.z(), std::hypot(d.x(), d.y()), std::fabs(d.z()));
    f << line;
  }
  if (!f.flush()) throw std::runtime_error("cannot write " + path);
}

void jsonErrorStats(JsonWriter& j, const char* key, const io::ErrorStats& s) {
  j.beginObject(key)
      .value("rms_m", s.rms_m, 4)
      .value("median_m", s.median_m, 4)
      .value("p95_m", s.p95_m, 4)
      .value("max_m", s.max_m, 4)
      .endObject();
}

void jsonClass(JsonWriter& j, const char* key, const io::ClassStats& c) {
  j.beginObject(key).value("epochs", c.epochs);
  jsonErrorStats(j, "horizontal", c.horizontal);
  jsonErrorStats(j, "vertical", c.vertical);
  jsonErrorStats(j, "spatial", c.spatial);
  j.endObject();
}

std::string toJson(const EvalArgs& a, const LoadedTruth& truth, const io::SolutionStats& st) {
  JsonWriter j;
  j.beginObject()
      .value("solution", a.solution)
      .value("truth", a.truth)
      .value("truth_kind", truth.kind)
      .value("interval_s", st.interval_s, 3)
      .value("reference_epochs", st.referenceEpochs)
      .value("solution_epochs", st.solutionEpochs)
      .value("evaluated_epochs", st.evaluatedEpochs)
      .value("epochs_with_solution", st.epochsWithSolution)
      .value("fixed_epochs", st.fixedEpochs)
      .value("fix_rate_pct", 100.0 * st.fixRate(), 2)
      .value("availability_pct", 100.0 * st.availability(), 2)
      .value("wrong_fixes", st.wrongFixes)
      .value("wrong_fix_threshold_m", a.settings.wrongFixThreshold_m, 3);
  jsonClass(j, "all", st.all);
  jsonClass(j, "fixed", st.fixed);
  jsonClass(j, "float", st.floating);
  return j.endObject().str();
}

std::string tableRow(const char* name, const io::ClassStats& c) {
  using io::formatOrDash;
  const bool any = c.epochs > 0;
  char buf[400];
  std::snprintf(buf, sizeof buf, "| %s | %zu | %s | %s | %s | %s | %s | %s | %s | %s |\n", name, c.epochs,
                formatOrDash(c.horizontal.rms_m, 3, any).c_str(), formatOrDash(c.horizontal.median_m, 3, any).c_str(),
                formatOrDash(c.horizontal.p95_m, 3, any).c_str(), formatOrDash(c.horizontal.max_m, 3, any).c_str(),
                formatOrDash(c.vertical.rms_m, 3, any).c_str(), formatOrDash(c.vertical.median_m, 3, any).c_str(),
                formatOrDash(c.vertical.p95_m, 3, any).c_str(), formatOrDash(c.vertical.max_m, 3, any).c_str());
  return buf;
}

std::string toTable(const EvalArgs& a, const LoadedTruth& truth, const io::SolutionStats& st) {
  char head[1024];
  const char* kind = truth.kind == "static" ? "static point"
                     : truth.kind == "pos"  ? "reference .pos"
                     : truth.kind == "nmea" ? "NMEA GGA time series"
                                            : "time series";
  std::snprintf(head, sizeof head,
                "solution: %s (%zu epochs, %zu with truth)\n"
                "truth:    %s (%s)\n"
                "reference epochs: %zu every %.3f s; with a solution %zu (availability %.1f %%); "
                "fixed %zu (fix rate %.1f %%); wrong fixes %zu (fixed, 3-D error > %.3f m)\n\n",
                a.solution.c_str(), st.solutionEpochs, st.evaluatedEpochs, a.truth.c_str(), kind, st.referenceEpochs,
                st.interval_s, st.epochsWithSolution, 100.0 * st.availability(), st.fixedEpochs, 100.0 * st.fixRate(),
                st.wrongFixes, a.settings.wrongFixThreshold_m);
  std::string t = head;
  t += "| epochs | n | H RMS m | H median m | H 95% m | H max m | V RMS m | V median m | V 95% m | V max m |\n";
  t += "|---|---|---|---|---|---|---|---|---|---|\n";
  t += tableRow("all", st.all) + tableRow("fixed", st.fixed) + tableRow("float", st.floating);
  return t;
}

}  // namespace

io::TruthTrajectory readTruthFile(const std::string& path, double maxGap_s) {
  if (endsWith(path, ".pos")) return truthFromPos(path, maxGap_s).trajectory;
  if (io::looksLikeNmeaFile(path)) return truthFromNmea(path, maxGap_s, std::nullopt).trajectory;  // dates from RMC/ZDA
  return io::TruthTrajectory::fromFile(path, maxGap_s);
}

void printEvalHelp() {
  std::printf(
      "usage: gssrtk eval --sol S.pos --truth T [--json] [--per-epoch E.csv] [--max-gap S] [options]\n"
      "\n"
      "Compares a solution with truth in the local east/north/up frame at the truth and reports fix\n"
      "rate, availability, horizontal / vertical errors (RMS, median, 95th percentile, max) for all,\n"
      "fixed-only (Q=1) and float-only (Q=2) epochs, and wrong fixes (doc/usage.md).\n"
      "\n"
      "Options:\n"
      "  --sol S.pos       solution, RTKLIB .pos format (ours or rnx2rtkp's; GPST/UTC, ECEF or llh)\n"
      "  --truth T         a file with one 'x y z' ECEF line (static), a CSV gps_week,tow_s,x,y,z\n"
      "                    (time series, linearly interpolated), or a reference .pos file (its fixed\n"
      "                    epochs, or all its epochs if none is fixed), or an NMEA log (GGA fixes of\n"
      "                    quality > 0; height = altitude + geoid separation; date from RMC/ZDA,\n"
      "                    else the solution's first day)\n"
      "  --json            JSON on stdout instead of the table\n"
      "  --per-epoch CSV   write gps_week,tow_s,q,east_m,north_m,up_m,horizontal_m,vertical_m per epoch\n"
      "  --max-gap S       do not interpolate truth across gaps longer than S seconds (default %.1f)\n"
      "  --wrong-fix M     a fixed epoch with a 3-D error above M metres is a wrong fix (default 0.10)\n"
      "  --interval S      reference epoch grid (default: the solution's median epoch step)\n"
      "\n"
      "fix rate = fixed reference epochs / reference epochs; availability = reference epochs with a\n"
      "solution / reference epochs. Reference epochs: the grid instants with truth (static truth: from\n"
      "the first to the last solution epoch).\n"
      "\n"
      "Exit codes: 0 ok, 2 usage, 3 input error (unreadable file, or no solution epoch with truth;\n"
      "the statistics are still printed), 1 output error.\n"
      "\n"
      "Examples:\n"
      "  gssrtk eval --sol rover.pos --truth truth.xyz\n"
      "  gssrtk eval --sol rover.pos --truth truth.csv --json --per-epoch errors.csv\n"
      "  gssrtk eval --sol ours.pos --truth rnx2rtkp.pos\n",
      io::TruthTrajectory::kDefaultMaxGap_s);
}

int runEval(const std::vector<std::string>& args) {
  try {
    const EvalArgs a = parseEvalArgs(args);
    if (a.help) {
      printEvalHelp();
      return kExitOk;
    }
    const std::vector<io::SolutionEpoch> solution = io::readPosFile(a.solution);
    const LoadedTruth truth =
        loadTruth(a, solution.empty() ? std::nullopt : std::optional<gnss::GpsTime>(solution.front().time));
    std::vector<io::EpochError> perEpoch;
    const io::SolutionStats st =
        io::SolutionEvaluator(truth.trajectory, a.settings).evaluate(solution, a.perEpoch.empty() ? nullptr : &perEpoch);
    if (!a.perEpoch.empty()) writePerEpoch(a.perEpoch, perEpoch);
    const std::string report = a.json ? toJson(a, truth, st) : toTable(a, truth, st);
    std::fwrite(report.data(), 1, report.size(), stdout);
    if (st.evaluatedEpochs == 0) {
      std::fprintf(stderr, "gssrtk eval: %s: no solution epoch has truth (%zu epochs read)\n", a.solution.c_str(),
                   solution.size());
      return kExitInput;
    }
    return std::fflush(stdout) == 0 ? kExitOk : 1;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gssrtk eval: %s\n", e.what());
    return kExitUsage;
  } catch (const gnss::InputError& e) {
    std::fprintf(stderr, "gssrtk eval: %s\n", e.what());
    return kExitInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gssrtk eval: %s\n", e.what());
    return 1;
  }
}

}  // namespace gss::app
