// gssrtk demo: simulate -> solve with every implemented mode (and rnx2rtkp) -> evaluate against
// truth -> one side-by-side table. The steps call the same code as `gssrtk simulate` (sim::runScenario)
// and `gssrtk solve` (runSolve), in process; solver messages go to a log file per mode.
#include "cmd_demo.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli_args.h"
#include "cmd_plot.h"
#include "commands.h"
#include "demo_preset.h"
#include "gss/gnss/error.h"
#include "gss/io/solution_eval.h"
#include "gss/sim/scenario_config.h"
#include "gss/sim/scenario_runner.h"

namespace gss::app {

namespace {

namespace fs = std::filesystem;

constexpr double kDemoDuration_s = 600.0;

struct DemoArgs {
  bool help = false, noRtklib = false;
  std::string outDir = "gssrtk-demo", scenario, seed, duration;
};

DemoArgs parseDemoArgs(const std::vector<std::string>& args) {
  DemoArgs a;
  for (OptionReader opt(args); opt.next();) {
    const std::string& arg = opt.name();
    if (arg == "--help" || arg == "-h") { a.help = true; continue; }
    if (arg == "--no-rnx2rtkp") { a.noRtklib = true; continue; }
    if (arg == "--out-dir") a.outDir = opt.value();
    else if (arg == "--scenario") a.scenario = opt.value();
    else if (arg == "--seed") a.seed = opt.value();
    else if (arg == "--duration") a.duration = opt.value();
    else throw UsageError("unknown option '" + arg + "' (see gssrtk demo --help)");
  }
  if (a.outDir.empty()) throw UsageError("--out-dir must not be empty");
  if (!a.seed.empty()) {
    const double s = parseNumber(a.seed, "--seed");
    if (s < 0 || s != double(static_cast<long long>(s))) throw UsageError("--seed must be an integer >= 0");
  }
  if (!a.duration.empty() && parseNumber(a.duration, "--duration") <= 0) throw UsageError("--duration must be > 0");
  return a;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/** Sends this process's stdout and stderr to a file while alive (the in-process solver prints
 *  its progress and summary there), restoring both on destruction. */
class OutputToFile {
 public:
  explicit OutputToFile(const std::string& path) {
    std::fflush(stdout), std::fflush(stderr);
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) return;
    savedOut_ = ::dup(1), savedErr_ = ::dup(2);
    ::dup2(fd, 1), ::dup2(fd, 2);
    ::close(fd);
  }
  ~OutputToFile() {
    std::fflush(stdout), std::fflush(stderr);
    if (savedOut_ >= 0) ::dup2(savedOut_, 1), ::close(savedOut_);
    if (savedErr_ >= 0) ::dup2(savedErr_, 2), ::close(savedErr_);
  }
  OutputToFile(const OutputToFile&) = delete;
  OutputToFile& operator=(const OutputToFile&) = delete;

 private:
  int savedOut_ = -1, savedErr_ = -1;
};

std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/** One solver run: what was run, how long it took and how it did. */
struct SolverRun {
  std::string name, posFile, logFile;
  int exitCode = 0;
  double seconds = 0;
  std::optional<io::SolutionStats> stats;
  std::string problem;  ///< why there are no statistics
};

SolverRun runGssrtkMode(const std::string& mode, const sim::ScenarioSummary& s, const fs::path& dir) {
  SolverRun r;
  r.name = "gssrtk " + mode;
  r.posFile = (dir / ("gssrtk-" + mode + ".pos")).string();
  r.logFile = (dir / ("gssrtk-" + mode + ".log")).string();
  char base[128];
  std::snprintf(base, sizeof base, "%.4f,%.4f,%.4f", s.baseEcef_m[0], s.baseEcef_m[1], s.baseEcef_m[2]);
  std::vector<std::string> args = {"--mode", mode, "--rover", s.roverObs, "--base", s.baseObs, "--base-pos", base,
                                   "--out", r.posFile};
  for (const std::string& n : s.navFiles) args.insert(args.end(), {"--nav", n});
  std::error_code ec;
  fs::remove(r.posFile, ec);  // never evaluate a stale file of an earlier run
  const auto t0 = std::chrono::steady_clock::now();
  {
    OutputToFile log(r.logFile);
    r.exitCode = runSolve(args);
  }
  r.seconds = secondsSince(t0);
  if (r.exitCode != 0) r.problem = "gssrtk solve exit " + std::to_string(r.exitCode) + ", see " + r.logFile;
  return r;
}

bool haveRnx2rtkp() { return std::system("command -v rnx2rtkp >/dev/null 2>&1") == 0; }

SolverRun runRnx2rtkp(const sim::ScenarioSummary& s, const fs::path& dir) {
  SolverRun r;
  r.name = "rnx2rtkp -c";
  r.posFile = (dir / "rnx2rtkp-c.pos").string();
  r.logFile = (dir / "rnx2rtkp-c.log").string();
  char base[128];
  std::snprintf(base, sizeof base, "%.4f %.4f %.4f", s.baseEcef_m[0], s.baseEcef_m[1], s.baseEcef_m[2]);
  // The options of doc/simulator.md: kinematic, L1+L2, 15 deg mask, ECEF output, combined solution.
  std::string cmd = "rnx2rtkp -k " + shellQuote(s.rtklibConf) + " -p 2 -f 2 -m 15 -v 3 -e -r " + base + " -c -o " +
                    shellQuote(r.posFile) + " " + shellQuote(s.roverObs) + " " + shellQuote(s.baseObs);
  for (const std::string& n : s.navFiles) cmd += " " + shellQuote(n);
  cmd += " >" + shellQuote(r.logFile) + " 2>&1";
  std::error_code ec;
  fs::remove(r.posFile, ec);
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  r.seconds = secondsSince(t0);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 1;
  if (r.exitCode != 0 || !fs::exists(r.posFile)) r.problem = "rnx2rtkp failed, see " + r.logFile;
  return r;
}

void evaluate(SolverRun& r, const io::TruthTrajectory& truth) {
  if (!r.problem.empty()) return;
  try {
    r.stats = io::SolutionEvaluator(truth).evaluate(io::readPosFile(r.posFile));
  } catch (const gnss::InputError& e) {
    r.problem = e.what();
  }
}

std::string tableRow(const SolverRun& r) {
  if (!r.stats) return "| " + r.name + " | " + r.problem + " | | | | | | " + io::formatOrDash(r.seconds, 2) + " |";
  const io::SolutionStats& st = *r.stats;
  const bool any = st.all.epochs > 0;
  char buf[512];
  std::snprintf(buf, sizeof buf, "| %s | %zu/%zu | %s | %s | %s | %s | %zu | %s |", r.name.c_str(),
                st.epochsWithSolution, st.referenceEpochs, io::formatOrDash(100.0 * st.fixRate(), 1).c_str(),
                io::formatOrDash(st.all.horizontal.rms_m, 3, any).c_str(),
                io::formatOrDash(st.all.vertical.rms_m, 3, any).c_str(),
                io::formatOrDash(st.all.spatial.p95_m, 3, any).c_str(), st.wrongFixes,
                io::formatOrDash(r.seconds, 2).c_str());
  return buf;
}

std::string scenarioLine(const sim::ScenarioSummary& s, const std::string& seed, double duration_s, double rate_Hz) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "Scenario %s: %.0f s at %.3g Hz, seed %s; rover: median %.0f satellites (%.0f in canyons), "
                "%.0f%% of the time in %zu canyons; %zu slips, %zu losses of lock, %zu code outliers, %zu outages.",
                s.name.c_str(), duration_s, rate_Hz, seed.c_str(),
                s.medianTracked, s.medianTrackedInCanyon, 100.0 * s.canyonFraction, s.canyonWindows, s.slips,
                s.lockLosses, s.outliers, s.outages);
  return buf;
}

/** Loads the scenario: --scenario FILE, else the built-in preset (also written to the folder so
 *  that the run can be repeated with `gssrtk simulate --scenario`). */
sim::ScenarioConfig loadScenario(const DemoArgs& a, const fs::path& dir, std::string& scenarioFile) {
  scenarioFile = a.scenario;
  if (scenarioFile.empty()) {
    scenarioFile = (dir / (std::string(kDemoPresetName) + ".ini")).string();
    std::ofstream f(scenarioFile);
    f << kDemoPresetText;
    if (!f.flush()) throw std::runtime_error("cannot write " + scenarioFile);
  }
  sim::ScenarioConfig cfg;
  cfg.loadFile(scenarioFile);
  cfg.set("scenario.duration_s", a.duration.empty() ? std::to_string(int(kDemoDuration_s)) : a.duration);
  if (!a.seed.empty()) cfg.set("scenario.seed", a.seed);
  return cfg;
}

/** errors.png (every evaluated run against truth) and track.png (fbkf, else the first run) when
 *  the plot library loads; returns the summary line naming them or saying why there are none. */
std::string plotRuns(const std::vector<SolverRun>& runs, const io::TruthTrajectory& truth, const fs::path& dir) {
  std::vector<LabelledPos> plotted;
  std::string track;
  for (const SolverRun& r : runs) {
    if (!r.stats || r.stats->evaluatedEpochs == 0) continue;
    plotted.push_back({r.posFile, r.name});
    if (track.empty() || r.name == "gssrtk fbkf") track = r.posFile;
  }
  if (plotted.empty()) return "Figures: none (no solution to plot).\n";
  std::string note;
  const std::vector<std::string> files = writeDemoPlots(plotted, truth, track, dir.string(), note);
  if (files.empty()) return "Figures: none (" + note + ").\n";
  std::string line = "Figures:";
  for (const std::string& f : files) line += " " + fs::path(f).filename().string();
  return line + " (gssrtk plot).\n";
}

void writeSummary(const fs::path& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f.flush()) throw std::runtime_error("cannot write " + path.string());
}

int runDemoSteps(const DemoArgs& a) {
  const fs::path dir(a.outDir);
  fs::create_directories(dir);
  std::string scenarioFile;
  const sim::ScenarioConfig cfg = loadScenario(a, dir, scenarioFile);
  const double duration_s = cfg.number("scenario.duration_s", kDemoDuration_s);
  const double rate_Hz = cfg.number("scenario.rate_hz", 1.0);
  const std::string seed = cfg.text("scenario.seed", "1");

  std::printf("gssrtk demo: simulating %s into %s/ ...\n", scenarioFile.c_str(), a.outDir.c_str());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const sim::ScenarioSummary sim = sim::runScenario(cfg, dir.string());
  const double simSeconds = secondsSince(t0);
  const io::TruthTrajectory truth = io::TruthTrajectory::fromFile(sim.truthCsv);

  std::vector<SolverRun> runs;
  for (const std::string& mode : knownSolveModes()) {  // every `gssrtk solve` mode
    std::printf("gssrtk demo: gssrtk solve --mode %s ...\n", mode.c_str());
    std::fflush(stdout);
    runs.push_back(runGssrtkMode(mode, sim, dir));
  }
  const bool rtklib = !a.noRtklib && haveRnx2rtkp();
  if (rtklib) {
    std::printf("gssrtk demo: rnx2rtkp -c ...\n");
    runs.push_back(runRnx2rtkp(sim, dir));
  }
  for (SolverRun& r : runs) evaluate(r, truth);

  std::string md = "# gssrtk demo\n\n" + scenarioLine(sim, seed, duration_s, rate_Hz) + "\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "Simulated in %.2f s. Errors against the exact truth (%s), local ENU frame.\n\n",
                simSeconds, sim.truthCsv.c_str());
  md += buf;
  md += "| mode | epochs | fix % | H RMS m | V RMS m | 3-D 95th m | wrong fixes | time s |\n";
  md += "|---|---|---|---|---|---|---|---|\n";
  for (const SolverRun& r : runs) md += tableRow(r) + "\n";
  md += "\nepochs: reference epochs with a solution / reference epochs; fix %: Q=1 / reference epochs; "
        "wrong fixes: fixed epochs more than 10 cm off.\n";
  if (!rtklib) md += a.noRtklib ? "rnx2rtkp: skipped (--no-rnx2rtkp).\n" : "rnx2rtkp: not installed (apt-get install rtklib).\n";
  md += plotRuns(runs, truth, dir);
  const fs::path summary = dir / "demo-summary.md";
  writeSummary(summary, md);
  std::printf("\n%s\nFiles: %s/ (rover.obs base.obs nav truth.csv, *.pos, *.log, demo-summary.md)\n", md.c_str(),
              a.outDir.c_str());
  const bool allOk = std::all_of(runs.begin(), runs.end(), [](const SolverRun& r) { return r.stats.has_value(); });
  return allOk ? kExitOk : 1;
}

}  // namespace

void printDemoHelp() {
  std::printf(
      "usage: gssrtk demo [--out-dir DIR] [--scenario FILE.ini] [--seed K] [--duration S] [--no-rnx2rtkp]\n"
      "\n"
      "Simulates a 10-minute urban drive (built-in urban-canyon preset: city grid, street canyons with\n"
      "NLOS and multipath, slips, outliers; nominal GPS+Galileo constellation; seed 1), solves it with\n"
      "every implemented `gssrtk solve` mode (spp, forward, backward, fbkf, gss) and with Debian's\n"
      "`rnx2rtkp -c` when installed, and prints a side-by-side table against truth: epochs, fix rate,\n"
      "horizontal and vertical RMS, 3-D 95th percentile, wrong fixes (> 10 cm) and run time.\n"
      "\n"
      "Options:\n"
      "  --out-dir DIR    output folder (default ./gssrtk-demo): the scenario, rover.obs, base.obs,\n"
      "                   nav.rnx, truth.csv, one .pos and .log per solver, demo-summary.md,\n"
      "                   errors.png and track.png (when the plot library is built)\n"
      "  --scenario FILE  another scenario INI (e.g. config/scenarios/severe.ini)\n"
      "  --seed K         random seed (default: the scenario's, 1 for the built-in preset)\n"
      "  --duration S     simulated time [s] (default 600)\n"
      "  --no-rnx2rtkp    do not run rnx2rtkp even when it is installed\n"
      "\n"
      "Exit codes: 0 success, 2 usage error, 3 input error, 1 a solver or an output failed.\n"
      "\n"
      "Examples:\n"
      "  gssrtk demo\n"
      "  gssrtk demo --out-dir /tmp/demo --seed 7\n"
      "  gssrtk demo --scenario config/scenarios/open-sky.ini --out-dir /tmp/open\n");
}

int runDemo(const std::vector<std::string>& args) {
  try {
    const DemoArgs a = parseDemoArgs(args);
    if (a.help) {
      printDemoHelp();
      return kExitOk;
    }
    return runDemoSteps(a);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gssrtk demo: %s\n", e.what());
    return kExitUsage;
  } catch (const gnss::InputError& e) {
    std::fprintf(stderr, "gssrtk demo: %s\n", e.what());
    return kExitInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gssrtk demo: %s\n", e.what());
    return 1;
  }
}

}  // namespace gss::app
