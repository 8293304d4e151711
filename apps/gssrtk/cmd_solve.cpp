// `gssrtk solve`: reads rover (and base) observations and navigation files, runs the chosen
// estimator (SPP, or the RTK filter in rtk_run.cpp) and writes an RTKLIB-compatible .pos file.
#include <array>
#include <string>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

#include "cli_args.h"
#include "commands.h"
#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/error.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/gnss/spp.h"
#include "gss/io/pos_writer.h"
#include "gss_settings.h"
#include "ini_config.h"
#include "progress_meter.h"
#include "rtklib_conf.h"
#include "sat_status_writer.h"
#include "rtk_run.h"
#include "rtk_settings.h"
#include "solve_inputs.h"
#include "solution_outputs.h"
#include "spp_settings.h"

namespace gss::app {

namespace {

constexpr int kNumStatuses = int(gnss::SppStatus::NoRedundancy) + 1;

struct RunStats {
  std::size_t epochs = 0, solutions = 0, exclusions = 0;
  std::array<std::size_t, kNumStatuses> byStatus{};
  double seconds = 0;
};

gnss::SppOptions resolveSppOptions(const SolveArgs& a, IniConfig& cfg) {
  gnss::SppOptions opt = sppOptionsFromConfig(cfg);
  if (a.elmask_deg) opt.elevationMask_rad = *a.elmask_deg * gnss::kDegToRad;
  if (a.systems) gnss::parseSystemMask(*a.systems, opt.systems);
  for (const std::string& k : cfg.unusedKeysToReport())
    if (!a.quiet) std::fprintf(stderr, "gssrtk solve: note: setting %s is not used by mode spp\n", k.c_str());
  return opt;
}

io::PosHeader makeHeader(const SolveInputs& in, const gnss::SppOptions& opt) {
  io::PosHeader h;
  h.program = "gssrtk 0.1.0";
  h.inputFiles = in.inputFiles;
  h.mode = "single";
  char buf[128];
  std::snprintf(buf, sizeof buf, "elev mask : %.1f deg", opt.elevationMask_rad * gnss::kRadToDeg);
  h.options.push_back(buf);
  h.options.push_back("navi sys  : " + gnss::systemMaskToString(opt.systems));
  h.options.push_back(std::string("ionos opt : ") + (opt.useIonosphere ? "broadcast klobuchar" : "off"));
  h.options.push_back(std::string("tropo opt : ") + (opt.useTroposphere ? "saastamoinen" : "off"));
  h.options.push_back("ephemeris : broadcast");
  std::snprintf(buf, sizeof buf, "code error: a=%.3f m b=%.3f m (b^2/sin^%d el)", opt.errorA_m, opt.errorB_m,
                opt.elevationWeightPower);
  h.options.push_back(buf);
  return h;
}

/** GPST of the solution: the receiver time tag corrected by the estimated receiver clock (GPS's,
 *  else the first system's), as RTKLIB reports it. */
gnss::GpsTime solutionTime(const gnss::SppSolution& s) {
  for (int g = 0; g < gnss::kNumSystems; ++g)
    if (s.hasClock[std::size_t(g)]) return s.time - s.clockBias_m[std::size_t(g)] / gnss::kSpeedOfLight_mps;
  return s.time;
}

void printSummary(const RunStats& st, const gnss::EpochSource& rover) {
  std::fprintf(stderr, "gssrtk solve: %s: %zu epochs, %zu solutions (single), %zu without solution",
               rover.fileName().c_str(), st.epochs, st.solutions, st.epochs - st.solutions);
  for (int i = 1; i < kNumStatuses; ++i)
    if (st.byStatus[std::size_t(i)])
      std::fprintf(stderr, "; %s: %zu", gnss::toString(gnss::SppStatus(i)), st.byStatus[std::size_t(i)]);
  std::fprintf(stderr, "\ngssrtk solve: %zu satellites excluded by RAIM; %.3f s (%.0f epochs/s)\n", st.exclusions,
               st.seconds, st.seconds > 0 ? double(st.epochs) / st.seconds : 0.0);
  const std::string w = rover.warnings().summary();
  if (!w.empty()) std::fprintf(stderr, "gssrtk solve: warnings in %s:\n%s\n", rover.fileName().c_str(), w.c_str());
}

int runSpp(const SolveArgs& a, const gnss::SppOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const SolveInputs in = openSolveInputs(a, false);  // a RINEX --base is validated, not used by SPP
  const gnss::EphemerisStore store(in.nav);
  if (store.size() == 0) throw gnss::InputError(in.navigationName, 0, "no usable broadcast ephemeris");
  gnss::EpochSource& rover = *in.rover;

  io::SolutionOutputSet outputs = openSolutionOutputs(a, makeHeader(in, opt), a.basePosition_m);
  std::optional<SatStatusWriter> satStatus;
  if (!a.satStatus.empty()) satStatus.emplace(a.satStatus, SatStatusLayout::Spp);

  gnss::SppSolver solver(opt);
  gnss::ObservationEpoch epoch;
  Eigen::Vector3d guess = rover.header().hasApproxPosition ? rover.header().approxPosition_m : Eigen::Vector3d::Zero();
  RunStats st;
  ProgressMeter progress("gssrtk solve: spp", 0, "epochs", a.quiet);
  while (rover.next(epoch)) {
    if (epoch.flag != gnss::EpochFlag::Ok && epoch.flag != gnss::EpochFlag::PowerFailure) continue;
    ++st.epochs;
    progress.update(st.epochs);
    const gnss::SppSolution* sp = &solver.solve(epoch, store, guess);
    // A poor start (wrong header position, a far previous fix) can keep the iteration from settling:
    // retry once from the Earth's centre, which always converges for a sound geometry.
    if (sp->status == gnss::SppStatus::NotConverged && !guess.isZero())
      sp = &solver.solve(epoch, store, Eigen::Vector3d::Zero());
    const gnss::SppSolution& s = *sp;
    if (satStatus) satStatus->write(s);
    ++st.byStatus[std::size_t(s.status)];
    if (!s.ok()) continue;
    st.exclusions += s.excludedSatellites.size();
    io::PosRecord r;
    r.time = solutionTime(s);
    r.position_m = s.position_m;
    r.covariance_m2 = s.covariance_m2;
    r.quality = io::SolutionQuality::Single;
    r.numSatellites = s.numSatellites;
    if (outputs.write(r)) {
      ++st.solutions;
      guess = s.position_m;  // the next epoch starts from here
    }
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  if (!a.quiet) printSummary(st, rover);
  if (st.solutions == 0) {
    std::fprintf(stderr, "gssrtk solve: no solution at all; %s not written\n", outputList(a).c_str());
    return kExitNoSolution;  // the writers' destructors remove the temporary files
  }
  outputs.commitAll();
  if (satStatus) satStatus->commit();
  return kExitOk;
}

}  // namespace

void printSolveHelp() {
  std::printf(
      "usage: gssrtk solve --rover FILE [--base FILE] --nav FILE [--nav FILE ...] --out FILE\n"
      "       gssrtk solve --rawlog FILE.rawlog [--nav FILE ...] --out FILE\n"
      "                    [--mode spp|forward|backward|fbkf|gss|gss-window] [--window N]\n"
      "                    [--base-pos X,Y,Z | --base-llh LAT,LON,H] [--config FILE.ini|FILE.conf]\n"
      "                    [--set section.key=value]... [--systems G,R,E,C,J] [--freqs 1|2|3]\n"
      "                    [--elmask DEG] [--ratio R] [--armode off|continuous|instantaneous|fix-and-hold]\n"
      "                    [--sat-status FILE] [--format NAME] [--origin LAT,LON,H] [--quiet]\n"
      "\n"
      "Computes receiver positions and writes them to every --out file (an RTKLIB-compatible .pos:\n"
      "ECEF x/y/z, GPS week and time of week, Q=1 fix, 2 float, 5 single; or another format, below).\n"
      "Observation files: RINEX 2.10-4.00, plain, gzip or Hatanaka; navigation files: RINEX 2-4\n"
      "broadcast ephemerides (give several --nav).\n"
      "\n"
      "  --rawlog F       read rover (sensorLabel ROVER), base (BASE) and the navigation data from one\n"
      "                   GNSS rawlog written by `gssrtk convert`, instead of --rover/--base (which must\n"
      "                   then not be given); --nav files are optional and are added to the rawlog's\n"
      "                   navigation data. Same results as from the RINEX files it was made of.\n"
      "  --mode spp       single point positioning on L1/E1/B1I/G1 code\n"
      "  --mode forward   RTK Kalman filter (needs a base), forward in time; backward: time reversed;\n"
      "  --mode fbkf      both, combined epoch by epoch (Q=1 fixed, 2 float in the .pos file)\n"
      "  --mode gss       the forward filter, then one factor graph of the whole file: per-epoch\n"
      "                   positions, one constant ambiguity per arc, motion and Doppler factors,\n"
      "                   integer ambiguity resolution inside the graph ([gss] keys; doc/design.md)\n"
      "  --mode gss-window  the same graph over a fixed-lag sliding window of N epochs (--window N,\n"
      "                   default [gss] window_epochs = 10): each epoch is output when it leaves the\n"
      "                   window, older ones are marginalised into a prior; the window's state\n"
      "                   does not grow with the file (the prepared observations do, as in fbkf)\n"
      "  --window N       epochs of the gss-window graph (whole number >= 3)\n"
      "  --out FILE       an output; repeat for several, all written from the same solutions and\n"
      "                   committed together (none is left if one fails). Format from the name:\n"
      "                   .pos RTKLIB ECEF, .llh.pos/.llh RTKLIB lat/lon/height, .csv, .tum (evo),\n"
      "                   .kml, .geojson, .nmea (RMC+GGA+GST), .rawlog (MRPT CObservationGPS),\n"
      "                   .pose3d (MRPT CPose3DInterpolator text); doc/formats.md has every column\n"
      "  --format NAME    the format of the --out that follows: pos|xyz, llh, csv, tum, kml, geojson,\n"
      "                   nmea, rawlog, pose3d (e.g. --format llh --out rover.pos)\n"
      "  --origin L,L,H   origin (deg, deg, m ellipsoidal) of the east/north/up of csv, tum, pose3d;\n"
      "                   default the base position (--base-pos/--base-llh, RTK: the one used), else\n"
      "                   the first solution\n"
      "  --quiet, -q      nothing on stderr but errors (otherwise: progress with epochs/s and ETA on a\n"
      "                   terminal, a line every 10 s when redirected, notes, and a closing summary)\n"
      "  --sat-status F   per-epoch satellite lines (CSV, doc/formats.md); spp: week,tow_s,sat,used,\n"
      "                   az_deg,el_deg,residual_m,sigma_m; forward/backward/fbkf: one line per\n"
      "                   satellite, frequency and filter pass with the DD reference, phase and code\n"
      "                   DD residuals and sigmas, used/rejected flags, arc id and lock count (fbkf:\n"
      "                   the forward pass's lines, then the backward pass's, pass column F/B);\n"
      "                   gss, gss-window: the graph's post-fit SD residuals less their group's\n"
      "                   common mode per solved position (pass G; gss-window: in the window that\n"
      "                   outputs the position)\n"
      "  --config F.ini   settings in [section] key = value form; --set overrides them, and the\n"
      "                   dedicated flags (--elmask, --systems) override both\n"
      "  --config F.conf  an RTKLIB options file (rnx2rtkp -k, rtkpost): pos1-posmode, -soltype (mode),\n"
      "                   -frequency, -elmask, -navsys, -exclsats, -ionoopt, -tropopt, -dynamics,\n"
      "                   pos2-armode, -arthres, -arminfix, -elmaskar, -arlockcnt, -maxage, -rejionno,\n"
      "                   -slipthres, stats-eratio1, -errphase, -errphaseel, -prnaccelh/v, -prnbias,\n"
      "                   ant2-postype llh|xyz with ant2-pos1..3 (base position), out-solformat are\n"
      "                   translated; every other key is listed as ignored. Flags win over the file\n"
      "%s"
      "\n"
      "Exit codes: 0 success, 2 usage error, 3 input error (file:line: problem), 4 no solution.\n"
      "\n"
      "Examples:\n"
      "  gssrtk solve --mode spp --rover rover.obs --nav base.nav --out rover.pos\n"
      "  gssrtk solve --mode fbkf --rawlog nagoya.rawlog --out nagoya.pos --base-pos X,Y,Z\n"
      "  gssrtk solve --mode fbkf --rawlog nagoya.rawlog --base-pos X,Y,Z --out n.pos --out n.kml \\\n"
      "               --out n.csv --out n.rawlog --format llh --out n_llh.pos\n"
      "  gssrtk solve --rover SEPT078M1.21O --nav SEPT078M.21P --out spp.pos --systems G,E,J --elmask 10\n"
      "  gssrtk solve --rover r.obs --nav gps.23N --nav gal.23L --out r.pos --set spp.err_a=0.5 \\\n"
      "               --sat-status r.sat.csv\n",
      (std::string(sppSettingsHelp()) + rtkSettingsHelp() + gssSettingsHelp()).c_str());
}

namespace {

/** `--config FILE.conf`: an RTKLIB options file; command-line flags win over it. */
void applyRtklibConf(SolveArgs& a, IniConfig& cfg) {
  const RtklibConfImport imp = importRtklibConf(a.config, cfg);
  if (imp.mode && !a.modeGiven) a.mode = *imp.mode;
  if (imp.basePosition_m && !a.basePosition_m) a.basePosition_m = imp.basePosition_m;
  // out-solformat applies to the .pos outputs whose format came from the extension (not --format):
  // llh flavour; enu and nmea are separate formats here (.csv / .nmea), so only a note.
  if (imp.solutionFormat && *imp.solutionFormat == "llh") {
    for (OutputSpec& o : a.outputs)
      if (!o.formatGiven && o.format == io::SolutionFormat::PosXyz) o.format = io::SolutionFormat::PosLlh;
  } else if (imp.solutionFormat && *imp.solutionFormat != "xyz" && !a.quiet) {
    std::fprintf(stderr, "gssrtk solve: note: %s: out-solformat=%s: .pos files stay xyz; use --out X.%s\n",
                 a.config.c_str(), imp.solutionFormat->c_str(), *imp.solutionFormat == "enu" ? "csv (east/north/up)" : "nmea");
  }
  if (!imp.ignored.empty() && !a.quiet) {
    std::string list;
    for (const std::string& k : imp.ignored) list += "\n  " + k;
    std::fprintf(stderr, "gssrtk solve: note: %zu RTKLIB options of %s have no gssrtk counterpart and were ignored:%s\n",
                 imp.ignored.size(), a.config.c_str(), list.c_str());
  }
}

}  // namespace

int runSolve(const std::vector<std::string>& args) {
  try {
    SolveArgs a = parseSolveArgs(args);
    if (a.help) {
      printSolveHelp();
      return kExitOk;
    }
    IniConfig cfg;
    if (isRtklibConfName(a.config)) applyRtklibConf(a, cfg);
    else if (!a.config.empty()) cfg.loadFile(a.config);
    for (const std::string& s : a.sets) cfg.set(s);
    if (a.mode != "spp") return runRtk(a, cfg);
    return runSpp(a, resolveSppOptions(a, cfg));
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gssrtk solve: %s\n(see gssrtk solve --help)\n", e.what());
    return kExitUsage;
  } catch (const gnss::InputError& e) {
    std::fprintf(stderr, "gssrtk solve: %s\n", e.what());
    return kExitInput;
  }
}

}  // namespace gss::app
