#include "gss/sim/scenario_settings.h"

#include <cmath>
#include <cstdio>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/signal.h"

namespace gss::sim {

namespace {
using gnss::GnssSystem;
using gnss::kDegToRad;

void parseCodes(const ScenarioConfig& cfg, const std::string& key, GnssSystem sys, const std::string& fallback,
                SignalSet& out) {
  ScenarioConfig dflt;
  std::vector<std::string> items = cfg.has(key) ? cfg.list(key) : std::vector<std::string>{};
  if (!cfg.has(key)) {
    dflt.set(key, fallback);
    items = dflt.list(key);
  }
  auto& codes = out.codes[std::size_t(sys)];
  for (const std::string& it : items) {
    if (it.size() != 2 || gnss::carrierFrequency_Hz(sys, it[0]) <= 0)
      cfg.fail(key, "'" + it + "' is not a band+attribute of " + gnss::systemName(sys) + " (e.g. 1C, 2W)");
    codes.push_back(gnss::SignalCode{it[0], it[1]});
  }
}
}  // namespace

SignalSet signalSetFromConfig(const ScenarioConfig& cfg) {
  SignalSet s;
  const std::string sys = cfg.text("scenario.systems", "G,E");
  if (!gnss::parseSystemMask(sys, s.systems)) cfg.fail("scenario.systems", "expected letters G, R, E, C, J");
  parseCodes(cfg, "signals.gps", GnssSystem::GPS, "1C,2W", s);
  parseCodes(cfg, "signals.galileo", GnssSystem::Galileo, "1C,7Q", s);
  parseCodes(cfg, "signals.beidou", GnssSystem::BeiDou, "2I,7I", s);
  parseCodes(cfg, "signals.qzss", GnssSystem::QZSS, "1C,2L", s);
  // GLONASS G1/G2 are FDMA (frequency from the satellite's channel); 3x is the CDMA G3.
  parseCodes(cfg, "signals.glonass", GnssSystem::GLONASS, "1C,2C", s);
  return s;
}

NoiseSettings noiseFromConfig(const ScenarioConfig& c) {
  NoiseSettings n;
  n.codeZenith_m = c.number("noise.code_zenith_m", n.codeZenith_m, 0, 100);
  n.phaseZenith_m = c.number("noise.phase_zenith_m", n.phaseZenith_m, 0, 1);
  n.dopplerZenith_Hz = c.number("noise.doppler_zenith_hz", n.dopplerZenith_Hz, 0, 100);
  n.codeMultipath_m = c.number("noise.code_multipath_m", n.codeMultipath_m, 0, 100);
  n.phaseMultipath_m = c.number("noise.phase_multipath_m", n.phaseMultipath_m, 0, 1);
  n.multipathTau_s = c.number("noise.multipath_tau_s", n.multipathTau_s, 0, 1e5);
  n.cn0Zenith_dBHz = c.number("noise.cn0_zenith_dbhz", n.cn0Zenith_dBHz, 20, 60);
  n.cn0Horizon_dBHz = c.number("noise.cn0_horizon_dbhz", n.cn0Horizon_dBHz, 20, 60);
  return n;
}

CanyonSettings canyonFromConfig(const ScenarioConfig& c) {
  CanyonSettings s;
  s.fraction = c.number("canyon.fraction", s.fraction, 0, 1);
  s.meanWindow_s = c.number("canyon.mean_window_s", s.meanWindow_s, 1, 1e6);
  s.setbackMin_m = c.number("canyon.setback_min_m", s.setbackMin_m, 1, 500);
  s.setbackMax_m = c.number("canyon.setback_max_m", s.setbackMax_m, s.setbackMin_m, 500);
  s.heightMin_m = c.number("canyon.height_min_m", s.heightMin_m, 0, 1000);
  s.heightMax_m = c.number("canyon.height_max_m", s.heightMax_m, s.heightMin_m, 1000);
  s.buildingLength_m = c.number("canyon.building_length_m", s.buildingLength_m, 1, 1000);
  s.gapFraction = c.number("canyon.gap_fraction", s.gapFraction, 0, 1);
  s.antennaHeight_m = c.number("canyon.antenna_height_m", s.antennaHeight_m, 0, 10);
  s.nlosTrackProbability = c.number("canyon.nlos_track_probability", s.nlosTrackProbability, 0, 1);
  return s;
}

CanyonErrorSettings canyonErrorsFromConfig(const ScenarioConfig& c) {
  CanyonErrorSettings s;
  s.codeNoise_m = c.number("canyon.code_noise_m", s.codeNoise_m, 0, 100);
  s.phaseNoise_m = c.number("canyon.phase_noise_m", s.phaseNoise_m, 0, 1);
  s.codeMultipath_m = c.number("canyon.code_multipath_m", s.codeMultipath_m, 0, 100);
  s.phaseMultipath_m = c.number("canyon.phase_multipath_m", s.phaseMultipath_m, 0, 1);
  s.multipathTau_s = c.number("canyon.multipath_tau_s", s.multipathTau_s, 0, 1e5);
  s.dopplerFactor = c.number("canyon.doppler_factor", s.dopplerFactor, 0, 100);
  s.cn0Drop_dB = c.number("canyon.cn0_drop_db", s.cn0Drop_dB, 0, 30);
  s.nlosCn0Drop_dB = c.number("canyon.nlos_cn0_drop_db", s.nlosCn0Drop_dB, 0, 30);
  s.lockLossPerSatPerS = c.number("canyon.lock_loss_per_sat_per_s", s.lockLossPerSatPerS, 0, 1);
  return s;
}

FaultSettings faultsFromConfig(const ScenarioConfig& c) {
  FaultSettings f;
  f.lockLossPerSatPerS = c.number("faults.lock_loss_per_sat_per_s", f.lockLossPerSatPerS, 0, 1);
  f.reacquireMin_s = c.number("faults.reacquire_min_s", f.reacquireMin_s, 0, 3600);
  f.reacquireMax_s = c.number("faults.reacquire_max_s", f.reacquireMax_s, f.reacquireMin_s, 3600);
  f.slipsPerHour = c.number("faults.slips_per_hour", f.slipsPerHour, 0, 1e5);
  f.slipLliFraction = c.number("faults.slip_lli_fraction", f.slipLliFraction, 0, 1);
  f.slipSameCyclesAllBands = c.flag("faults.slip_same_cycles", f.slipSameCyclesAllBands);
  f.slipMaxCycles = c.integer("faults.slip_max_cycles", f.slipMaxCycles, 1, 1000000);
  f.outliersPerHour = c.number("faults.outliers_per_hour", f.outliersPerHour, 0, 1e5);
  f.outlierMin_m = c.number("faults.outlier_min_m", f.outlierMin_m, 0, 1e5);
  f.outlierMax_m = c.number("faults.outlier_max_m", f.outlierMax_m, f.outlierMin_m, 1e5);
  return f;
}

OutageSettings outagesFromConfig(const ScenarioConfig& c) {
  OutageSettings o;
  o.perHour = c.number("faults.outages_per_hour", o.perHour, 0, 3600);
  o.mean_s = c.number("faults.outage_mean_s", o.mean_s, 1, 86400);
  return o;
}

ClockSettings clockFromConfig(const ScenarioConfig& c, const std::string& sec, const ClockSettings& d) {
  ClockSettings s = d;
  s.offset_s = c.number(sec + ".offset_s", s.offset_s, -1, 1);
  s.drift_sps = c.number(sec + ".drift_sps", s.drift_sps, -1e-3, 1e-3);
  s.randomWalk_sps = c.number(sec + ".random_walk_sps", s.randomWalk_sps, 0, 1e-6);
  s.millisecondJumps = c.flag(sec + ".ms_jumps", s.millisecondJumps);
  return s;
}

AtmosphereSettings atmosphereFromConfig(const ScenarioConfig& c) {
  AtmosphereSettings a;
  a.ionoScale = c.number("atmosphere.iono_scale", a.ionoScale, 0, 10);
  a.ionoGradient_mmPerKm = c.number("atmosphere.iono_gradient_mm_per_km", a.ionoGradient_mmPerKm, -100, 100);
  a.tropoGradient_mmPerKm = c.number("atmosphere.tropo_gradient_mm_per_km", a.tropoGradient_mmPerKm, -100, 100);
  a.gradientAzimuth_rad = c.number("atmosphere.gradient_azimuth_deg", 45.0, -360, 360) * kDegToRad;
  return a;
}

std::optional<gnss::GpsTime> timeFromConfig(const ScenarioConfig& c, const std::string& key) {
  const std::string v = c.text(key, "");
  if (v.empty()) return std::nullopt;
  gnss::CalendarTime ct;
  char tail = 0;
  if (std::sscanf(v.c_str(), "%d-%d-%d %d:%d:%lf%c", &ct.year, &ct.month, &ct.day, &ct.hour, &ct.minute, &ct.second,
                  &tail) != 6 ||
      ct.year < 1980 || ct.year > 2099 || ct.month < 1 || ct.month > 12 || ct.day < 1 || ct.day > 31 || ct.hour < 0 ||
      ct.hour > 23 || ct.minute < 0 || ct.minute > 59 || ct.second < 0 || ct.second >= 60)
    c.fail(key, "expected 'YYYY-MM-DD hh:mm:ss' (GPST)");
  return gnss::GpsTime::fromCalendar(ct);
}

Eigen::Vector3d basePositionFromConfig(const ScenarioConfig& c) {
  if (c.has("base.ecef")) {
    const Eigen::Vector3d p = c.triple("base.ecef", Eigen::Vector3d::Zero());
    if (p.norm() < 6.0e6 || p.norm() > 7.0e6) c.fail("base.ecef", "not a position near the Earth's surface");
    return p;
  }
  const Eigen::Vector3d llh = c.triple("base.llh", Eigen::Vector3d(48.78, 9.18, 300.0));
  if (std::fabs(llh.x()) > 90 || std::fabs(llh.y()) > 360 || std::fabs(llh.z()) > 9000)
    c.fail("base.llh", "expected latitude [deg], longitude [deg], height [m]");
  return gnss::geodeticToEcef({llh.x() * kDegToRad, llh.y() * kDegToRad, llh.z()});
}

std::unique_ptr<Trajectory> trajectoryFromConfig(const ScenarioConfig& c, const Eigen::Vector3d& base_m,
                                                 const gnss::GpsTime& start, double duration_s, uint64_t seed) {
  // Every rover key is read (and checked) whatever the kind, so presets can list them all.
  const std::string kind = c.text("rover.trajectory", "static");
  const std::string csv = c.text("rover.csv", "");
  const Eigen::Vector3d off = c.triple("rover.offset_enu_m", Eigen::Vector3d(0, 0, 0));
  const double heading = c.number("rover.heading_deg", 0, -360, 360) * kDegToRad;
  const double speed = c.number("rover.speed_mps", 10, 0.1, 100);
  const double accel = c.number("rover.accel_mps2", 1.5, 0.1, 20);
  const double length = c.number("rover.length_m", 1000, 10, 1e6), stop = c.number("rover.stop_s", 10, 0, 3600);
  const double radius = c.number("rover.radius_m", 200, 5, 1e5);
  CityGridSettings g;
  g.speed_mps = speed;
  g.accel_mps2 = accel;
  g.startHeading_rad = heading;
  g.blockLength_m = c.number("rover.block_length_m", g.blockLength_m, 20, 5000);
  g.turnRadius_m = c.number("rover.turn_radius_m", g.turnRadius_m, 2, g.blockLength_m / 3);
  g.turnSpeed_mps = c.number("rover.turn_speed_mps", g.turnSpeed_mps, 0.5, speed);
  g.turnProbability = c.number("rover.turn_probability", g.turnProbability, 0, 1);
  g.stopProbability = c.number("rover.stop_probability", g.stopProbability, 0, 1);
  g.stopMean_s = c.number("rover.stop_mean_s", g.stopMean_s, 0, 3600);
  g.seed = seed;
  if (kind == "csv") {
    if (csv.empty()) c.fail("rover.trajectory", "trajectory csv needs rover.csv = path");
    return std::make_unique<CsvTrajectory>(csv);
  }
  const Eigen::Matrix3d enuToEcef = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(base_m)).transpose();
  const Eigen::Vector3d startPos = base_m + enuToEcef * off;
  if (kind == "static") return std::make_unique<StaticTrajectory>(startPos, heading);
  if (kind == "straight") return std::make_unique<StraightTrajectory>(startPos, start, heading, length, speed, accel, stop);
  if (kind == "loop") return std::make_unique<LoopTrajectory>(startPos, start, radius, speed);
  if (kind == "city_grid") return std::make_unique<CityGridTrajectory>(startPos, start, duration_s, g);
  c.fail("rover.trajectory", "expected static, straight, loop, city_grid or csv");
}

}  // namespace gss::sim
