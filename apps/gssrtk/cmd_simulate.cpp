// gssrtk simulate: parses the command line, loads the scenario INI, applies the command-line
// overrides as config keys and runs gss::sim (simulation or degradation). No physics here.
#include "cmd_simulate.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "cli_args.h"
#include "cmd_degrade.h"
#include "progress_meter.h"
#include "gss/gnss/error.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/sim/degrader.h"
#include "gss/sim/fault_log.h"
#include "gss/sim/scenario_config.h"
#include "gss/sim/scenario_runner.h"
#include "gss/sim/trajectory.h"

namespace gss::app {

namespace {

struct SimulateArgs {
  bool help = false, quiet = false;
  std::string scenario, outDir, degrade, truth;
  std::vector<std::string> nav, sets;
  std::string duration, rate, seed;
};

SimulateArgs parseSimulateArgs(const std::vector<std::string>& args, const std::string& command) {
  SimulateArgs a;
  for (OptionReader opt(args); opt.next();) {
    const std::string& arg = opt.name();
    if (arg == "--help" || arg == "-h") { a.help = true; continue; }
    if (arg == "--quiet" || arg == "-q") { a.quiet = true; continue; }
    if (arg == "--scenario") a.scenario = opt.value();
    else if (arg == "--out-dir") a.outDir = opt.value();
    else if (arg == "--degrade") a.degrade = opt.value();
    else if (arg == "--truth") a.truth = opt.value();
    else if (arg == "--nav") {
      for (std::string& n : opt.valueAndFollowing()) a.nav.push_back(std::move(n));
    } else if (arg == "--set") a.sets.push_back(opt.value());
    else if (arg == "--duration") a.duration = opt.value();
    else if (arg == "--rate") a.rate = opt.value();
    else if (arg == "--seed") a.seed = opt.value();
    else throw UsageError("unknown option '" + arg + "' (see gssrtk " + command + " --help)");
  }
  if (a.help) return a;
  if (command == "degrade") {
    if (a.degrade.empty()) throw UsageError("the rover recording to degrade is required (gssrtk degrade ROVER.obs ...)");
    if (!a.duration.empty() || !a.rate.empty()) throw UsageError("--duration and --rate are simulation options");
  }
  if (a.outDir.empty()) throw UsageError("--out-dir is required");
  if (!a.degrade.empty() && a.truth.empty()) throw UsageError("--degrade needs --truth T.csv");
  if (!a.degrade.empty() && a.nav.empty()) throw UsageError("--degrade needs --nav (satellite directions)");
  if (a.degrade.empty() && a.scenario.empty()) throw UsageError("--scenario is required");
  if (!a.duration.empty() && parseNumber(a.duration, "--duration") <= 0) throw UsageError("--duration must be > 0");
  if (!a.rate.empty() && parseNumber(a.rate, "--rate") <= 0) throw UsageError("--rate must be > 0");
  if (!a.seed.empty() && parseNumber(a.seed, "--seed") < 0) throw UsageError("--seed must be >= 0");
  return a;
}

sim::ScenarioConfig loadConfig(const SimulateArgs& a) {
  sim::ScenarioConfig cfg;
  if (!a.scenario.empty()) cfg.loadFile(a.scenario);
  for (const std::string& s : a.sets) {
    if (s.find('=') == std::string::npos || s.find('.') == std::string::npos)
      throw UsageError("--set: expected section.key=value: '" + s + "'");
    cfg.set(s);
  }
  if (!a.duration.empty()) cfg.set("scenario.duration_s", a.duration);
  if (!a.rate.empty()) cfg.set("scenario.rate_hz", a.rate);
  if (!a.seed.empty()) cfg.set("scenario.seed", a.seed);
  if (!a.nav.empty() && a.degrade.empty()) {
    std::string list;
    for (const std::string& n : a.nav) list += (list.empty() ? "" : ",") + n;
    cfg.set("nav.files", list);
  }
  return cfg;
}

/** Notes the keys nobody read. Degrading reads only a few sections of a full scenario file, so
 *  there only the command-line overrides (--set: no file) are reported, to catch a mistyped key. */
void reportUnused(const sim::ScenarioConfig& cfg, bool overridesOnly = false) {
  for (const std::string& k : cfg.unusedKeys()) {
    if (overridesOnly && !cfg.entries().at(k).file.empty()) continue;
    std::fprintf(stderr, "gssrtk simulate: note: setting %s is not used\n", k.c_str());
  }
}

int runDegrade(const SimulateArgs& a, const sim::ScenarioConfig& cfg) {
  gnss::NavigationData nav;
  for (const std::string& n : a.nav) gnss::readRinexNav(n, nav);
  const gnss::EphemerisStore store(nav);
  const sim::CsvTrajectory truth(a.truth);
  const sim::DegraderSettings set = sim::degraderSettingsFromConfig(cfg);
  reportUnused(cfg, true);
  std::filesystem::create_directories(a.outDir);
  const std::string out = (std::filesystem::path(a.outDir) / std::filesystem::path(a.degrade).filename()).string();
  const std::string outObs = out.size() > 3 && out.substr(out.size() - 3) == ".gz" ? out.substr(0, out.size() - 3) : out;
  const std::string faultsCsv = (std::filesystem::path(a.outDir) / "faults.csv").string();
  sim::FaultLog log(faultsCsv);
  sim::Degrader d(store, truth, set);
  const sim::DegraderStats st = d.run(a.degrade, outObs, log);
  log.close();
  const DegradeManifest manifest{a.degrade, outObs, a.truth, a.scenario, faultsCsv, a.nav, set.seed, st};
  writeDegradeManifest((std::filesystem::path(a.outDir) / "faults.json").string(), manifest, cfg);
  if (!a.quiet)
    std::printf("degraded %s -> %s\n  epochs in %zu, out %zu (%zu without truth, passed through), in canyon %zu\n"
                "  median satellites: in %.0f, out %.0f, out in canyons %.0f\n"
                "  slips %zu, lock losses %zu, outliers %zu, outages %zu; faults: %s/faults.csv, faults.json\n",
                a.degrade.c_str(), outObs.c_str(), st.epochsIn, st.epochsOut, st.epochsWithoutTruth, st.canyonEpochs,
                st.medianSatsIn, st.medianSatsOut, st.medianSatsOutCanyon, st.slips, st.lockLosses, st.outliers,
                st.outages, a.outDir.c_str());
  return kExitOk;
}

int runSimulation(const SimulateArgs& a, const sim::ScenarioConfig& cfg) {
  // The scenario reports a fraction done: shown in per mille steps (epochs/s is not known here).
  ProgressMeter meter("gssrtk simulate", 1000, "steps", a.quiet);
  const sim::ScenarioSummary s =
      sim::runScenario(cfg, a.outDir, [&](double f) { meter.update(std::size_t(std::lround(1000.0 * f))); });
  meter.finish();
  reportUnused(cfg);
  if (!a.quiet) {
    std::printf("%s", s.text().c_str());
    std::printf("files: %s %s %s %s", s.roverObs.c_str(), s.baseObs.c_str(), s.truthCsv.c_str(), s.faultsCsv.c_str());
    for (const std::string& n : s.navFiles) std::printf(" %s", n.c_str());
    std::printf("\nrnx2rtkp -k %s -p 2 -f 2 -m 15 -v 3 -e -r %.4f %.4f %.4f -c -o out.pos %s %s", s.rtklibConf.c_str(),
                s.baseEcef_m[0], s.baseEcef_m[1], s.baseEcef_m[2], s.roverObs.c_str(), s.baseObs.c_str());
    for (const std::string& n : s.navFiles) std::printf(" %s", n.c_str());
    std::printf("\n");
  }
  return kExitOk;
}

}  // namespace

void printSimulateHelp() {
  std::printf(
      "usage: gssrtk simulate --scenario FILE.ini --out-dir DIR [options]\n"
      "       gssrtk simulate --degrade ROVER.obs --truth T.csv --nav NAV... --scenario FILE.ini --out-dir DIR\n"
      "\n"
      "Simulates base and rover observations of a scenario (RINEX 3.04), with exact truth, or makes a\n"
      "real rover recording hard (urban-canyon masking, NLOS, multipath, losses of lock, slips with and\n"
      "without LLI, code outliers, outages). Every knob is documented in config/scenarios/*.ini and\n"
      "doc/simulator.md. Output is deterministic for a given --seed.\n"
      "\n"
      "Options:\n"
      "  --scenario FILE   scenario INI (presets: config/scenarios/open-sky, suburban, urban-canyon,\n"
      "                    severe, long-baseline-20km, static-24h, kinematic-10hz-1h, open-sky-glonass)\n"
      "  --out-dir DIR     output folder: rover.obs base.obs nav truth.csv faults.csv base.xyz\n"
      "                    rnx2rtkp.conf summary.txt (degrade: degraded file, faults.csv, faults.json)\n"
      "  --nav FILE...     real RINEX nav file(s): satellites move as they did (default: the built-in\n"
      "                    nominal GPS/GLONASS/Galileo/BeiDou constellation, written to nav.rnx)\n"
      "  --duration S      duration [s] (overrides scenario.duration_s)\n"
      "  --rate HZ         observation rate (overrides scenario.rate_hz)\n"
      "  --seed K          random seed (overrides scenario.seed)\n"
      "  --set SEC.KEY=V   override any scenario key (repeatable)\n"
      "  --degrade OBS     degrade this real rover file instead of simulating (needs --truth, --nav)\n"
      "  --truth CSV       rover truth gps_week,tow_s,x,y,z (degrade)\n"
      "  --quiet           no progress or summary\n"
      "\n"
      "Examples:\n"
      "  gssrtk simulate --scenario config/scenarios/urban-canyon.ini --out-dir /tmp/uc --seed 7\n"
      "  gssrtk simulate --scenario config/scenarios/open-sky.ini --duration 3600 --rate 1 --out-dir /tmp/os\n"
      "  gssrtk simulate --scenario config/scenarios/open-sky.ini --nav RINEX_GN_Spirent.23N --out-dir /tmp/sp\n"
      "  gssrtk simulate --scenario config/scenarios/open-sky-glonass.ini --set scenario.systems=R --out-dir /tmp/glo\n"
      "  gssrtk simulate --degrade Rover-dynamic_MO_Spirent.obs --truth truth-dynamic.csv \\\n"
      "      --nav RINEX_GN_Spirent.23N RINEX_EN_Spirent.23L --scenario config/scenarios/urban-canyon.ini --out-dir /tmp/deg\n");
}

int runSimulate(const std::vector<std::string>& args, const char* command) {
  const std::string name = command;
  try {
    const SimulateArgs a = parseSimulateArgs(args, name);
    if (a.help) {
      if (name == "degrade") printDegradeHelp();
      else printSimulateHelp();
      return kExitOk;
    }
    const sim::ScenarioConfig cfg = loadConfig(a);
    return a.degrade.empty() ? runSimulation(a, cfg) : runDegrade(a, cfg);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gssrtk %s: %s\n", command, e.what());
    return kExitUsage;
  } catch (const gnss::InputError& e) {
    std::fprintf(stderr, "gssrtk %s: %s\n", command, e.what());
    return kExitInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gssrtk %s: %s\n", command, e.what());
    return 1;
  }
}

}  // namespace gss::app
