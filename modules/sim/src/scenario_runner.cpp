#include "gss/sim/nav_extension.h"
#include "gss/sim/scenario_runner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/error.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs_writer.h"
#include "gss/sim/nominal_constellation.h"
#include "gss/sim/rinex_nav_writer.h"
#include "gss/sim/scenario_settings.h"
#include "count_histogram.h"

namespace gss::sim {

namespace fs = std::filesystem;

namespace {

/** GLONASS COD/PHS/BIS (RINEX 3.04 A1,A3,1X,F8.3 x4): a simulated receiver has no code-phase
 *  biases, so all four FDMA signals get 0 (the writer copies this record from `lines`). */
std::string glonassZeroBiasLine() {
  std::string content;
  for (const char* type : {"C1C", "C1P", "C2C", "C2P"}) {
    char b[16];
    std::snprintf(b, sizeof b, " %s %8.3f", type, 0.0);
    content += b;
  }
  content.resize(60, ' ');
  return content + "GLONASS COD/PHS/BIS";
}

gnss::RinexObsHeader makeObsHeader(const SignalSet& signals, const std::string& marker, const Eigen::Vector3d& approx,
                                   double interval_s, const std::vector<std::string>& comments,
                                   const std::map<gnss::SatId, int>& glonassChannels) {
  gnss::RinexObsHeader h;
  h.version = 3.04;
  h.satelliteSystem = 'M';
  h.programName = "gssrtk simulate";
  h.runBy = "gssrtk";
  h.markerName = marker;
  h.markerType = "GEODETIC";
  h.observer = "simulation";
  h.agency = "gssrtk";
  h.receiverNumber = "0";
  h.receiverType = "GSSRTK SIMULATOR";
  h.receiverVersion = "0.1";
  h.antennaNumber = "0";
  h.antennaType = "SIMULATED NONE";
  h.hasApproxPosition = true;
  h.approxPosition_m = approx;
  h.interval_s = interval_s;
  h.signalStrengthUnit = "DBHZ";
  h.comments = comments;
  for (int s = 0; s < gnss::kNumSystems; ++s) {
    if (!(signals.systems & gnss::systemBit(gnss::GnssSystem(s)))) continue;
    for (const gnss::SignalCode& code : signals.codes[std::size_t(s)]) {
      for (const char kind : {'C', 'L', 'D', 'S'}) h.obsTypes[std::size_t(s)].push_back(std::string(1, kind) + code.toString());
      gnss::PhaseShift ps;
      ps.sys = gnss::GnssSystem(s);
      ps.obsType = "L" + code.toString();
      h.phaseShifts.push_back(ps);
    }
  }
  if (signals.systems & gnss::systemBit(gnss::GnssSystem::GLONASS)) {  // mandatory with GLONASS in RINEX 3.04
    h.glonassChannels = glonassChannels;
    h.lines.push_back(glonassZeroBiasLine());
  }
  return h;
}

/** FDMA channels of the simulated GLONASS satellites (GLONASS SLOT / FRQ #). */
std::map<gnss::SatId, int> glonassChannels(const gnss::EphemerisStore& store, const SignalSet& signals) {
  std::map<gnss::SatId, int> out;
  if (!(signals.systems & gnss::systemBit(gnss::GnssSystem::GLONASS))) return out;
  for (const gnss::SatId& sat : store.satellites())
    if (sat.sys == gnss::GnssSystem::GLONASS)
      if (const std::optional<int> k = store.glonassChannel(sat)) out[sat] = *k;
  return out;
}

/** Splits text into COMMENT-sized lines (60 characters). */
void addComment(std::vector<std::string>& out, const std::string& text) {
  std::string line;
  std::size_t b = 0;
  while (b < text.size()) {  // word wrap; a word longer than 60 characters is cut
    std::size_t e = text.find(' ', b);
    if (e == std::string::npos) e = text.size();
    const std::string word = text.substr(b, std::min<std::size_t>(e - b, 60));
    if (!line.empty() && line.size() + 1 + word.size() > 60) out.push_back(line), line.clear();
    line += (line.empty() ? "" : " ") + word;
    b = e + 1;
  }
  if (!line.empty()) out.push_back(line);
}

int rtklibNavsys(gnss::SystemMask m) {
  int n = 0;
  if (m & gnss::systemBit(gnss::GnssSystem::GPS)) n |= 1;
  if (m & gnss::systemBit(gnss::GnssSystem::GLONASS)) n |= 4;
  if (m & gnss::systemBit(gnss::GnssSystem::Galileo)) n |= 8;
  if (m & gnss::systemBit(gnss::GnssSystem::QZSS)) n |= 16;
  if (m & gnss::systemBit(gnss::GnssSystem::BeiDou)) n |= 32;
  return n;
}

void writeText(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f || std::fputs(text.c_str(), f) < 0 || std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
}

/** Everything the scenario needs before the epoch loop. */
struct Setup {
  uint64_t seed = 1;
  double rate_Hz = 1, duration_s = 600;
  gnss::GpsTime start;
  Eigen::Vector3d base_m;
  SignalSet signals;
  gnss::NavigationData nav;
  bool nominal = true;
  std::vector<std::string> navInputs;
  std::size_t extendedRecords = 0;  ///< Keplerian records added by the sidereal-day extension
  std::unique_ptr<Trajectory> rover;
};

bool simulatesGlonass(const SignalSet& signals) { return signals.systems & gnss::systemBit(gnss::GnssSystem::GLONASS); }

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

/** GLONASS asked for with real nav files: the files must hold GLONASS records with a frequency
 *  number (InputError naming the files otherwise). */
void checkGlonassRecords(const Setup& s) {
  const std::string files = joined(s.navInputs);
  if (s.nav.glonass.empty())
    throw gnss::InputError(files, 0, "scenario.systems includes GLONASS (R) but the nav file(s) hold no GLONASS record");
  const bool anyChannel = std::any_of(s.nav.glonass.begin(), s.nav.glonass.end(), [](const gnss::GlonassEphemeris& g) {
    return g.frequencyChannel >= -7 && g.frequencyChannel <= 13;
  });
  if (!anyChannel) throw gnss::InputError(files, 0, "no GLONASS record has a valid frequency number (-7..13): FDMA signals cannot be simulated");
}

/** ... and at least one of them (or of their sidereal copies) must be valid during the run. */
void checkGlonassCoverage(const Setup& s) {
  // The store uses a GLONASS record for +-30 min around its toe (ICD: tb every 30 min).
  const gnss::GpsTime end = s.start + s.duration_s;
  const bool covered = std::any_of(s.nav.glonass.begin(), s.nav.glonass.end(), [&](const gnss::GlonassEphemeris& g) {
    return g.toe - s.start >= -1800.0 && end - g.toe >= -1800.0;
  });
  if (covered) return;
  const auto [lo, hi] = std::minmax_element(s.nav.glonass.begin(), s.nav.glonass.end(),
                                            [](const auto& a, const auto& b) { return a.toe < b.toe; });
  const auto calendar = [](const gnss::GpsTime& t) {
    const gnss::CalendarTime c = t.toCalendar();
    char b[32];
    std::snprintf(b, sizeof b, "%04d-%02d-%02d %02d:%02d:%02.0f", c.year, c.month, c.day, c.hour, c.minute, c.second);
    return std::string(b);
  };
  throw gnss::InputError(joined(s.navInputs), 0,
                         "no GLONASS record is valid during the run (GLONASS records: toe " + calendar(lo->toe) + " to " +
                             calendar(hi->toe) + " GPST, each valid +-30 min); set scenario.start inside that span or use "
                             "nav.extend = sidereal");
}

Setup prepare(const ScenarioConfig& cfg) {
  Setup s;
  s.seed = uint64_t(cfg.number("scenario.seed", 1, 0, 9.0e15));
  s.rate_Hz = cfg.number("scenario.rate_hz", 1, 0.001, 100);
  s.duration_s = cfg.number("scenario.duration_s", 600, 1, 30 * 86400.0);
  s.base_m = basePositionFromConfig(cfg);
  s.signals = signalSetFromConfig(cfg);
  s.navInputs = cfg.list("nav.files");
  s.nominal = s.navInputs.empty();
  for (const std::string& f : s.navInputs) gnss::readRinexNav(f, s.nav);
  // GLONASS records are kept only when GLONASS is simulated: runs without it write (extended)
  // nav files exactly as before.
  if (!simulatesGlonass(s.signals)) s.nav.glonass.clear();
  else if (!s.nominal) checkGlonassRecords(s);
  std::optional<gnss::GpsTime> start = timeFromConfig(cfg, "scenario.start");
  const std::string kind = cfg.text("rover.trajectory", "static");
  if (!start && kind == "csv") {  // start at the first truth sample, on the epoch grid
    CsvTrajectory probe(cfg.text("rover.csv", ""));
    const double step = 1.0 / s.rate_Hz;
    const double t0 = std::ceil(probe.first().toSecondsDouble() / step - 1e-9) * step;
    start = gnss::GpsTime::fromSeconds(int64_t(std::floor(t0)), t0 - std::floor(t0));
    if (!cfg.has("scenario.duration_s")) s.duration_s = std::floor((probe.last() - *start) * s.rate_Hz) / s.rate_Hz;
  }
  if (!start && !s.nominal) {  // first whole minute after the earliest ephemeris of the files
    gnss::GpsTime first = gnss::GpsTime::fromSeconds(int64_t(1) << 40);
    for (const auto& k : s.nav.kepler) first = std::min(first, k.toe);
    if (s.nav.kepler.empty() && s.nav.glonass.empty())
      throw gnss::InputError(s.navInputs.front(), 0, "no Keplerian ephemeris in the nav files");
    if (!s.nav.glonass.empty()) {  // GLONASS simulated: not before its first record is valid (toe - 30 min)
      gnss::GpsTime firstGlonass = s.nav.glonass.front().toe;
      for (const auto& g : s.nav.glonass) firstGlonass = std::min(firstGlonass, g.toe);
      first = s.nav.kepler.empty() ? firstGlonass - 1800.0 : std::max(first, firstGlonass - 1800.0);
    }
    start = gnss::GpsTime::fromSeconds((first.wholeSeconds() + 59) / 60 * 60);
  }
  if (!start) start = gnss::GpsTime::fromCalendar({2023, 1, 8, 10, 0, 0.0});
  s.start = *start;
  const double recordInterval_s = cfg.number("nav.record_interval_s", 7200, 600, 7200);
  if (s.nominal) {
    NominalConstellationSettings n;
    n.systems = s.signals.systems;
    n.reference = s.start;
    n.first = s.start;
    n.last = s.start + s.duration_s;
    n.recordInterval_s = recordInterval_s;
    n.seed = s.seed;
    s.nav = makeNominalNavigation(n);
  }
  const std::string extend = cfg.text("nav.extend", "off");
  if (extend != "off" && extend != "sidereal")
    cfg.fail("nav.extend", "expected off or sidereal");
  if (extend == "sidereal" && !s.nominal) s.extendedRecords = extendBySiderealDays(s.nav, s.start, s.start + s.duration_s);
  if (simulatesGlonass(s.signals) && !s.nominal) checkGlonassCoverage(s);
  s.rover = trajectoryFromConfig(cfg, s.base_m, s.start, s.duration_s, s.seed);
  return s;
}

}  // namespace

std::string ScenarioSummary::text() const {
  char b[1024];
  std::snprintf(b, sizeof b,
                "scenario: %s\nepochs: %zu\nrover_epochs: %zu\nmedian_rover_sats: %.1f\nmedian_rover_sats_el15: %.1f\n"
                "median_rover_sats_in_canyon: %.1f\n"
                "canyon_fraction: %.3f\ncanyon_windows: %zu\nslips: %zu\nlock_losses: %zu\noutliers: %zu\noutages: %zu\n"
                "base_ecef_m: %.4f %.4f %.4f\n",
                name.c_str(), epochs, roverEpochs, medianTracked, medianTrackedAbove15, medianTrackedInCanyon, canyonFraction, canyonWindows,
                slips, lockLosses, outliers, outages, baseEcef_m[0], baseEcef_m[1], baseEcef_m[2]);
  return b;
}

ScenarioSummary runScenario(const ScenarioConfig& cfg, const std::string& outDir, const ProgressFn& progress) {
  Setup su = prepare(cfg);
  const std::string name = cfg.text("scenario.name", "scenario");
  const double elMask_rad = cfg.number("scenario.elevation_mask_deg", 5, 0, 60) * gnss::kDegToRad;
  ReceiverSettings roverSet, baseSet;
  roverSet.name = "rover";
  baseSet.name = "base";
  roverSet.noise = baseSet.noise = noiseFromConfig(cfg);
  roverSet.canyon = canyonErrorsFromConfig(cfg);
  roverSet.faults = faultsFromConfig(cfg);
  roverSet.elevationMask_rad = baseSet.elevationMask_rad = elMask_rad;
  ClockSettings baseClock, roverClock;
  baseClock.offset_s = 2.0e-8, baseClock.drift_sps = 1.0e-11;
  roverClock.offset_s = -4.0e-8, roverClock.drift_sps = 3.0e-11;
  baseSet.clock = clockFromConfig(cfg, "base_clock", baseClock);
  roverSet.clock = clockFromConfig(cfg, "rover_clock", roverClock);
  const AtmosphereSettings atmo = atmosphereFromConfig(cfg);
  const CanyonSettings canyonSet = canyonFromConfig(cfg);
  const OutageSettings outageSet = outagesFromConfig(cfg);
  (void)cfg.integer("canyon.max_sats", 0, 0, 200);  // read by the degrader only

  fs::create_directories(outDir);
  ScenarioSummary sum;
  sum.name = name;
  for (int i = 0; i < 3; ++i) sum.baseEcef_m[i] = su.base_m[i];

  // Navigation files: written (nominal) or copied (real).
  std::vector<std::string> comments;
  addComment(comments, "Simulated by gssrtk simulate, scenario '" + name + "', seed " + std::to_string(su.seed) + ".");
  if (su.nominal) {
    addComment(comments, "Orbits: gssrtk nominal constellation (see doc/simulator.md), written to nav.rnx.");
    sum.navFiles.push_back((fs::path(outDir) / "nav.rnx").string());
    writeRinexNav(sum.navFiles.back(), su.nav, {"gssrtk nominal constellation: synthetic orbits, not real"});
  } else if (su.extendedRecords > 0) {
    addComment(comments, "Orbits: the broadcast ephemerides of the given nav files, EXTENDED by " +
                             std::to_string(su.extendedRecords) + " records shifted by whole sidereal days (86164 s, "
                             "node longitude adjusted): the ground tracks and clocks of the files repeat every day; "
                             "geometry-realistic, not the real constellation of the other days. Written to nav.rnx " +
                             std::string(su.nav.glonass.empty() ? "(Keplerian records only)."
                                                                : "(Keplerian and GLONASS records)."));
    sum.navFiles.push_back((fs::path(outDir) / "nav.rnx").string());
    writeRinexNav(sum.navFiles.back(), su.nav,
                  {"gssrtk: broadcast records of the input files plus copies shifted by whole sidereal days",
                   "(86164 s, Omega0 adjusted): NOT the real ephemerides of the shifted days"});
  } else {
    addComment(comments, "Orbits: the broadcast ephemerides of the given nav files. No validity extension "
                         "(nav.extend = off): a satellite is simulated only while an ephemeris is valid.");
    for (const std::string& f : su.navInputs) {
      sum.navFiles.push_back((fs::path(outDir) / fs::path(f).filename()).string());
      fs::copy_file(f, sum.navFiles.back(), fs::copy_options::overwrite_existing);
    }
  }
  addComment(comments, "Truth: antenna at the true reception time (tag - receiver clock).");
  addComment(comments, "Ambiguities: random integers, a new one per arc (LLI set).");
  if (simulatesGlonass(su.signals))
    addComment(comments, "GLONASS: FDMA frequencies from the channels of the nav records (listed in the slot/"
                         "frequency record); no inter-frequency or code-phase biases (all 0 in the bias record).");
  const gnss::EphemerisStore store(su.nav);
  const std::map<gnss::SatId, int> channels = glonassChannels(store, su.signals);

  const double interval = 1.0 / su.rate_Hz;
  sum.roverObs = (fs::path(outDir) / "rover.obs").string();
  sum.baseObs = (fs::path(outDir) / "base.obs").string();
  sum.truthCsv = (fs::path(outDir) / "truth.csv").string();
  sum.faultsCsv = (fs::path(outDir) / "faults.csv").string();
  std::vector<std::string> roverComments = comments;
  addComment(roverComments, "Rover: " + su.rover->describe());
  gnss::RinexObsWriter roverOut(sum.roverObs, makeObsHeader(su.signals, "ROVER", su.rover->at(su.start).pos_m, interval,
                                                            roverComments, channels));
  gnss::RinexObsWriter baseOut(sum.baseObs, makeObsHeader(su.signals, "BASE", su.base_m, interval, comments, channels));
  TruthCsvWriter truthOut(sum.truthCsv, {"scenario " + name + ", seed " + std::to_string(su.seed),
                                         "rover antenna at the true reception time of each epoch tag"});
  FaultLog faults(sum.faultsCsv);

  ReceiverSimulator roverSim(store, su.signals, atmo, su.base_m, roverSet, su.seed, 1);
  ReceiverSimulator baseSim(store, su.signals, atmo, su.base_m, baseSet, su.seed, 2);
  const StaticTrajectory baseTraj(su.base_m, 0.0);
  CanyonSchedule schedule(canyonSet, su.seed);
  RandomStream outageRng(su.seed, 0x0A7A6E);
  std::unique_ptr<StreetCanyon> canyon;
  uint64_t canyonId = ~uint64_t(0);
  double along_m = 0, outageEnd_s = -1;
  Eigen::Vector3d lastRover = Eigen::Vector3d::Zero();
  bool haveLast = false;
  CountHistogram tracked, tracked15, trackedCanyon;
  std::size_t canyonEpochs = 0;
  gnss::ObservationEpoch epoch;
  TrajectoryState state;
  const EpochEnvironment open;
  const auto nEpochs = std::size_t(std::floor(su.duration_s * su.rate_Hz + 1e-9)) + 1;
  for (std::size_t i = 0; i < nEpochs; ++i) {
    const double t_s = double(i) * interval;
    const gnss::GpsTime tag = su.start + t_s;
    const double dt = i == 0 ? 0.0 : interval;
    if (baseSim.simulate(tag, dt, baseTraj, open, faults, epoch, state)) baseOut.write(epoch);
    ++sum.epochs;
    if (!su.rover->covers(tag)) continue;
    // Canyon windows and the street model of the current window.
    const bool inCanyon = schedule.inCanyon(t_s);
    if (inCanyon && schedule.windowId() != canyonId) {
      canyonId = schedule.windowId();
      canyon = std::make_unique<StreetCanyon>(canyonSet, su.seed, canyonId);
      along_m = 0;
      faults.add(tag, "rover", "*", "*", "canyon_start", double(canyonId), false);
    } else if (!inCanyon && canyon) {
      canyon.reset();
      canyonId = ~uint64_t(0);
      faults.add(tag, "rover", "*", "*", "canyon_end", 0, false);
    }
    // Outages: no rover observations at all, every arc restarts afterwards.
    if (t_s < outageEnd_s) continue;
    if (outageEnd_s >= 0) {
      outageEnd_s = -1;
      roverSim.loseAllLocks();
      faults.add(tag, "rover", "*", "*", "outage_end", 0, false);
    }
    if (outageSet.perHour > 0 && i > 0 && outageRng.chance(outageSet.perHour * interval / 3600.0)) {
      const double len = std::max(1.0, outageRng.exponential(outageSet.mean_s));
      outageEnd_s = t_s + len;
      faults.add(tag, "rover", "*", "*", "outage_start", len, false);
      continue;
    }
    const EpochEnvironment env{canyon.get(), along_m};
    const bool any = roverSim.simulate(tag, dt, *su.rover, env, faults, epoch, state);
    if (haveLast) along_m += (state.pos_m - lastRover).norm();
    lastRover = state.pos_m;
    haveLast = true;
    truthOut.write(tag, state.pos_m);
    tracked.add(roverSim.counts().tracked);
    tracked15.add(roverSim.counts().trackedAbove15);
    if (inCanyon) ++canyonEpochs, trackedCanyon.add(roverSim.counts().tracked);
    if (any) {
      roverOut.write(epoch);
      ++sum.roverEpochs;
    }
    if (progress && (i % 1000 == 0)) progress(double(i) / double(nEpochs));
  }
  roverOut.close();
  baseOut.close();
  truthOut.close();
  faults.close();
  sum.medianTracked = tracked.median();
  sum.medianTrackedAbove15 = tracked15.median();
  sum.medianTrackedInCanyon = trackedCanyon.median();
  sum.canyonFraction = sum.roverEpochs ? double(canyonEpochs) / double(sum.roverEpochs) : 0.0;
  sum.slips = faults.count("slip");
  sum.lockLosses = faults.count("lock_loss");
  sum.outliers = faults.count("outlier");
  sum.outages = faults.count("outage_start");
  sum.canyonWindows = faults.count("canyon_start");

  char conf[512];
  std::snprintf(conf, sizeof conf,
                "# rnx2rtkp (RTKLIB 2.4.3 b34) options for this scenario: no blank after '='\n"
                "pos1-navsys=%d\npos1-ionoopt=brdc\npos1-tropopt=saas\npos1-elmask=15\npos2-armode=continuous\n",
                rtklibNavsys(su.signals.systems));
  std::string confText = conf;
  // Simulated receivers have no GLONASS inter-frequency biases: rnx2rtkp may fix GLONASS too.
  if (simulatesGlonass(su.signals)) confText += "pos2-gloarmode=on\n";
  sum.rtklibConf = (fs::path(outDir) / "rnx2rtkp.conf").string();
  writeText(sum.rtklibConf, confText);
  char xyz[128];
  std::snprintf(xyz, sizeof xyz, "%.4f %.4f %.4f\n", su.base_m.x(), su.base_m.y(), su.base_m.z());
  writeText((fs::path(outDir) / "base.xyz").string(), xyz);
  writeText((fs::path(outDir) / "summary.txt").string(), sum.text());
  if (progress) progress(1.0);
  return sum;
}

}  // namespace gss::sim
