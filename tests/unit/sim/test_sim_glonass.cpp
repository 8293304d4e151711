// GLONASS in the simulator: the nominal FDMA constellation (real channel assignment, state-vector
// records that are samples of one orbit near the Kepler slots), the nav writer's GLONASS records,
// observations on each satellite's own frequencies, the RINEX 3.04 GLONASS headers, independence
// of the other systems' random draws, impairments on GLONASS, the sidereal-day extension of state
// vectors and the input errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <Eigen/Geometry>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/gnss/signal.h"
#include "gss/sim/nav_extension.h"
#include "gss/sim/nominal_constellation.h"
#include "gss/sim/receiver_simulator.h"
#include "gss/sim/rinex_nav_writer.h"
#include "gss/sim/scenario_runner.h"
#include "sim_test_util.h"

using namespace gss;

namespace {

constexpr gnss::GnssSystem R = gnss::GnssSystem::GLONASS;

sim::NominalConstellationSettings glonassSettings(double hours) {
  sim::NominalConstellationSettings s;
  s.systems = gnss::systemBit(gnss::GnssSystem::GPS) | gnss::systemBit(R);
  s.reference = s.first = sim::test::testStart();
  s.last = s.first + hours * 3600.0;
  return s;
}

/** UTC seconds of day of a GPST instant (for the tb grid checks). */
int64_t utcSecondOfDay(const gnss::GpsTime& t) {
  const int64_t u = t.wholeSeconds() - gnss::gpsMinusUtc_s(t);
  return ((u % 86400) + 86400) % 86400;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/** Every signal of a file: (epoch ms, sat + type) -> (code, phase, Doppler, C/N0). */
std::map<std::pair<long long, std::string>, std::array<double, 4>> signals(const std::string& path, gnss::SystemMask only) {
  std::map<std::pair<long long, std::string>, std::array<double, 4>> out;
  gnss::RinexObsReader r(path);
  gnss::ObservationEpoch ep;
  while (r.next(ep))
    for (const auto& so : ep.satellites) {
      if (!(only & gnss::systemBit(so.sat.sys))) continue;
      for (auto* s = ep.begin(so); s != ep.end(so); ++s)
        out[{std::llround(ep.time.toSecondsDouble() * 1000), so.sat.toString() + s->code.toString()}] = {
            s->pseudorange_m, s->carrierPhase_cyc, s->doppler_Hz, s->cn0_dBHz};
    }
  return out;
}

}  // namespace

TEST(SimGlonass, NominalChannelsAreTheRealAssignment) {
  std::map<int, int> uses;
  for (int slot = 1; slot <= 24; ++slot) {
    const int k = sim::nominalGlonassChannel(slot);
    EXPECT_GE(k, -7);
    EXPECT_LE(k, 6);
    ++uses[k];
    const int antipodal = (slot - 1) % 8 < 4 ? slot + 4 : slot - 4;  // 180 deg apart in the plane
    EXPECT_EQ(k, sim::nominalGlonassChannel(antipodal)) << slot;
  }
  for (const auto& [k, n] : uses) EXPECT_EQ(n, 2) << k;  // 12 channels, each shared by one pair
  // Broadcast values of 2024 (static-1m-nagoya-2024/base.nav).
  EXPECT_EQ(sim::nominalGlonassChannel(1), 1);
  EXPECT_EQ(sim::nominalGlonassChannel(2), -4);
  EXPECT_EQ(sim::nominalGlonassChannel(10), -7);
  EXPECT_EQ(sim::nominalGlonassChannel(24), 2);
  // G1 = 1602 + 0.5625 k MHz, G2 = 1246 + 0.4375 k MHz (the gnss helper the simulator uses).
  EXPECT_DOUBLE_EQ(gnss::carrierFrequency_Hz(R, '1', -7), 1598.0625e6);
  EXPECT_DOUBLE_EQ(gnss::carrierFrequency_Hz(R, '2', 6), 1248.625e6);
}

TEST(SimGlonass, NominalRecordsAreOneOrbitNearTheKeplerSlots) {
  const sim::NominalConstellationSettings set = glonassSettings(3);
  const gnss::NavigationData nav = sim::makeNominalNavigation(set);
  ASSERT_FALSE(nav.glonass.empty());
  std::map<gnss::SatId, std::vector<const gnss::GlonassEphemeris*>> bySat;
  for (const auto& g : nav.glonass) bySat[g.sat].push_back(&g);
  ASSERT_EQ(bySat.size(), 24u);
  double worstSwitch_m = 0, worstKepler_m = 0;
  for (const auto& [sat, recs] : bySat) {
    EXPECT_EQ(recs.front()->frequencyChannel, sim::nominalGlonassChannel(sat.prn));
    EXPECT_LE(recs.front()->toe - set.first, -1800.0);   // covers the run with margin
    EXPECT_GE(recs.back()->toe - set.last, 1800.0);
    for (std::size_t i = 0; i < recs.size(); ++i) {
      EXPECT_EQ(utcSecondOfDay(recs[i]->toe) % 1800, 0) << sat.toString();  // tb on the UTC half hours
      EXPECT_EQ(recs[i]->health, 0);
      EXPECT_LT(std::fabs(recs[i]->tauN_s), 2e-4);
      if (i == 0) continue;
      EXPECT_NEAR(recs[i]->toe - recs[i - 1]->toe, 1800.0, 1e-9);
      // No jump where the store switches record: both integrate to the same state at the midpoint.
      const gnss::GpsTime mid = recs[i - 1]->toe + 900.0;
      const gnss::SatelliteState a = gnss::glonassSatelliteState(*recs[i - 1], mid);
      const gnss::SatelliteState b = gnss::glonassSatelliteState(*recs[i], mid);
      worstSwitch_m = std::max(worstSwitch_m, (a.pos_m - b.pos_m).norm());
      EXPECT_LT((a.vel_mps - b.vel_mps).norm(), 1e-5) << sat.toString();
      EXPECT_NEAR(a.clockBias_s, b.clockBias_s, 1e-15) << sat.toString();
    }
    // Near the reference the records follow the slot's Kepler orbit (J2 pulls them off slowly).
    for (double dt : {-900.0, 0.0, 900.0, 1800.0}) {
      const gnss::GpsTime t = set.reference + dt;
      const gnss::GlonassEphemeris* nearest =
          *std::min_element(recs.begin(), recs.end(), [&](auto* x, auto* y) { return std::fabs(x->toe - t) < std::fabs(y->toe - t); });
      const gnss::SatelliteState s = gnss::glonassSatelliteState(*nearest, t);
      const gnss::SatelliteState k = sim::nominalGlonassKeplerState(sat.prn, set.reference, t, set.seed);
      worstKepler_m = std::max(worstKepler_m, (s.pos_m - k.pos_m).norm());
      // Orbit shape: radius and the inclination of the inertial angular momentum.
      EXPECT_NEAR(s.pos_m.norm(), 25508e3, 80e3) << sat.toString();
      const Eigen::Vector3d vInertial = s.vel_mps + Eigen::Vector3d(0, 0, gnss::kOmegaEarthGlonass_radps).cross(s.pos_m);
      const Eigen::Vector3d h = s.pos_m.cross(vInertial);
      EXPECT_NEAR(std::acos(h.z() / h.norm()) / gnss::kDegToRad, 64.8, 0.2) << sat.toString();
    }
  }
  std::printf("[ glonass ] worst record-switch jump %.2e m, worst distance to the Kepler slot %.1f m\n", worstSwitch_m,
              worstKepler_m);
  EXPECT_LT(worstSwitch_m, 0.01);
  EXPECT_LT(worstKepler_m, 500.0);
}

TEST(SimGlonass, NavWriterRoundTripsGlonassRecords) {
  const std::string d = sim::test::scratchDir("glo_nav");
  const gnss::NavigationData orig = sim::makeNominalNavigation(glonassSettings(1));
  sim::writeRinexNav(d + "/nav.rnx", orig, {"test"});
  const gnss::NavigationData back = gnss::readRinexNav(d + "/nav.rnx");
  EXPECT_EQ(back.warnings.total(), 0u) << back.warnings.summary();
  ASSERT_EQ(back.glonass.size(), orig.glonass.size());
  ASSERT_EQ(back.kepler.size(), orig.kepler.size());
  for (std::size_t i = 0; i < orig.glonass.size(); ++i) {
    const gnss::GlonassEphemeris &a = orig.glonass[i], &b = back.glonass[i];
    ASSERT_EQ(a.sat, b.sat);
    EXPECT_EQ(a.toe - b.toe, 0.0) << a.sat.toString();
    EXPECT_EQ(a.frameTime - b.frameTime, 0.0) << a.sat.toString();
    EXPECT_EQ(a.frequencyChannel, b.frequencyChannel);
    EXPECT_LT((a.pos_m - b.pos_m).norm(), 1e-3);  // km with 13 digits
    EXPECT_LT((a.vel_mps - b.vel_mps).norm(), 1e-7);
    EXPECT_NEAR(a.tauN_s, b.tauN_s, 1e-16);
    EXPECT_NEAR(a.gammaN, b.gammaN, 1e-24);
  }
}

TEST(SimGlonass, ObservationsUseEachSatellitesFrequency) {
  const gnss::NavigationData nav = sim::makeNominalNavigation(glonassSettings(2));
  const gnss::EphemerisStore store(nav);
  sim::SignalSet sig;
  sig.systems = gnss::systemBit(R);
  sig.codes[std::size_t(R)] = {{'1', 'C'}, {'2', 'C'}};
  sim::ReceiverSettings set;
  set.noise.codeZenith_m = set.noise.phaseZenith_m = set.noise.dopplerZenith_Hz = 0;
  set.noise.codeMultipath_m = set.noise.phaseMultipath_m = 0;
  set.clock.drift_sps = 0;
  const Eigen::Vector3d base = gnss::geodeticToEcef({48.78 * gnss::kDegToRad, 9.18 * gnss::kDegToRad, 300.0});
  sim::ReceiverSimulator rx(store, sig, sim::AtmosphereSettings{}, base, set, 7, 1);
  const sim::StaticTrajectory traj(base, 0.0);
  sim::FaultLog log;
  gnss::ObservationEpoch ep;
  sim::TrajectoryState truth;
  const gnss::Geodetic geo = gnss::ecefToGeodetic(base);
  ASSERT_TRUE(rx.simulate(sim::test::testStart(), 0.0, traj, {}, log, ep, truth));
  int checked = 0;
  std::set<int> channels;
  for (const auto& so : ep.satellites) {
    ASSERT_EQ(so.sat.sys, R);
    EXPECT_TRUE(so.glonassChannelKnown);
    EXPECT_EQ(so.glonassChannel, sim::nominalGlonassChannel(so.sat.prn));
    channels.insert(so.glonassChannel);
    gnss::SignalGeometry g;
    ASSERT_TRUE(gnss::computeSignalGeometry(store, so.sat, ep.time, ep.begin(so)->pseudorange_m, g));
    const gnss::AzEl azel = gnss::azimuthElevation(geo, base, g.sat.pos_m);
    for (auto* s = ep.begin(so); s != ep.end(so); ++s) {
      const double f = gnss::carrierFrequency_Hz(R, s->code.band, so.glonassChannel);
      // Ionosphere scaled by this satellite's own frequency: (f_L1 / f)^2 of the L1 delay.
      const double I = rx.ionosphere_m(R, f, geo, base, azel, ep.time);
      const double ratio = gnss::kFreqL1_Hz / f;
      EXPECT_NEAR(I, rx.ionosphere_m(gnss::GnssSystem::GPS, gnss::kFreqL1_Hz, geo, base, azel, ep.time) * ratio * ratio, 1e-9);
      EXPECT_GT(I, 0.5);
      // Phase - code = -2 I + lambda_k N with an integer N only for the channel's own wavelength.
      const double lambda = gnss::kSpeedOfLight_mps / f;
      const double n = (s->carrierPhase_cyc * lambda - s->pseudorange_m + 2 * I) / lambda;
      EXPECT_NEAR(n, std::round(n), 2e-3) << so.sat.toString() << " " << s->code.toString();
      ++checked;
    }
  }
  EXPECT_GE(checked, 10);
  EXPECT_GE(channels.size(), 3u);  // several FDMA frequencies in one epoch
}

TEST(SimGlonass, ObsFilesCarryTheGlonassHeaders) {
  const std::string d = sim::test::scratchDir("glo_hdr");
  sim::ScenarioConfig cfg;
  cfg.set("scenario.duration_s", "60");
  cfg.set("scenario.systems", "G,R");
  const sim::ScenarioSummary s = sim::runScenario(cfg, d);
  for (const std::string& file : {s.roverObs, s.baseObs}) {
    gnss::RinexObsReader r(file);
    const gnss::RinexObsHeader& h = r.header();
    EXPECT_EQ(h.obsTypes[std::size_t(R)], (std::vector<std::string>{"C1C", "L1C", "D1C", "S1C", "C2C", "L2C", "D2C", "S2C"}));
    ASSERT_EQ(h.glonassChannels.size(), 24u);
    for (const auto& [sat, k] : h.glonassChannels) EXPECT_EQ(k, sim::nominalGlonassChannel(sat.prn)) << sat.toString();
    bool bis = false;
    for (const std::string& l : h.lines)
      if (l.size() > 60 && l.compare(60, 19, "GLONASS COD/PHS/BIS") == 0) {
        bis = true;
        EXPECT_EQ(l.substr(0, 52), " C1C    0.000 C1P    0.000 C2C    0.000 C2P    0.000");
      }
    EXPECT_TRUE(bis);
    gnss::ObservationEpoch ep;
    std::size_t n = 0, glonassSats = 0;
    while (r.next(ep)) {
      ++n;
      for (const auto& so : ep.satellites) glonassSats += so.sat.sys == R;
    }
    EXPECT_EQ(n, 61u);
    EXPECT_GT(double(glonassSats) / double(n), 5.0);
    EXPECT_EQ(r.warnings().total(), 0u) << r.warnings().summary();
  }
  const std::string conf = slurp(s.rtklibConf);
  EXPECT_NE(conf.find("pos1-navsys=5\n"), std::string::npos) << conf;  // GPS 1 + GLONASS 4
  EXPECT_NE(conf.find("pos2-gloarmode=on\n"), std::string::npos) << conf;
  const gnss::NavigationData back = gnss::readRinexNav(s.navFiles.at(0));
  EXPECT_EQ(back.glonass.size() % 24, 0u);
  EXPECT_GT(back.glonass.size(), 0u);
}

TEST(SimGlonass, AddingGlonassLeavesTheOtherSystemsUnchanged) {
  const auto run = [](const std::string& systems, const std::string& dir) {
    sim::ScenarioConfig cfg;
    cfg.set("scenario.duration_s", "120");
    cfg.set("scenario.seed", "4");
    cfg.set("rover.trajectory", "loop");
    cfg.set("scenario.systems", systems);
    return sim::runScenario(cfg, dir);
  };
  const sim::ScenarioSummary a = run("G,E", sim::test::scratchDir("glo_ge")), b = run("G,R,E", sim::test::scratchDir("glo_gre"));
  const gnss::SystemMask ge = gnss::systemBit(gnss::GnssSystem::GPS) | gnss::systemBit(gnss::GnssSystem::Galileo);
  for (const auto& [fa, fb] : {std::pair{a.baseObs, b.baseObs}, std::pair{a.roverObs, b.roverObs}}) {
    const auto sa = signals(fa, ge), sb = signals(fb, ge);
    ASSERT_GT(sa.size(), 1000u);
    EXPECT_EQ(sa, sb) << fa;
  }
  EXPECT_EQ(slurp(a.truthCsv), slurp(b.truthCsv));
  EXPECT_GT(signals(b.roverObs, gnss::systemBit(R)).size(), 500u);
}

TEST(SimGlonass, ImpairmentsApplyToGlonass) {
  sim::ScenarioConfig cfg;
  cfg.set("scenario.duration_s", "600");
  cfg.set("scenario.systems", "R");
  cfg.set("rover.trajectory", "city_grid");
  cfg.set("canyon.fraction", "0.6");
  cfg.set("faults.slips_per_hour", "200");
  cfg.set("faults.outliers_per_hour", "100");
  cfg.set("faults.outages_per_hour", "20");
  cfg.set("faults.lock_loss_per_sat_per_s", "0.002");
  const sim::ScenarioSummary s = sim::runScenario(cfg, sim::test::scratchDir("glo_impair"));
  EXPECT_GT(s.slips, 5u);
  EXPECT_GT(s.lockLosses, 5u);
  EXPECT_GT(s.outliers, 2u);
  EXPECT_GT(s.canyonWindows, 0u);
  EXPECT_LT(s.medianTrackedInCanyon, s.medianTracked);  // buildings mask GLONASS too
  const std::string faults = slurp(s.faultsCsv);
  for (const char* kind : {",slip,", ",lock_loss,", ",outlier,", ",nlos_start,"})
    EXPECT_NE(faults.find(kind), std::string::npos) << kind;
  EXPECT_NE(faults.find(",R"), std::string::npos);
  EXPECT_EQ(faults.find(",G"), std::string::npos);
}

TEST(SimGlonass, SiderealShiftKeepsTheEarthFixedOrbitOnTheTbGrid) {
  const gnss::NavigationData nav = sim::makeNominalNavigation(glonassSettings(1));
  const int64_t day = int64_t(sim::kSiderealDayShift_s);
  for (const gnss::GlonassEphemeris& g : nav.glonass) {
    for (int64_t shift : {day, -day, 3 * day}) {
      const gnss::GlonassEphemeris s = sim::shiftGlonassEphemeris(g, shift);
      EXPECT_EQ(utcSecondOfDay(s.toe) % 900, 0) << g.sat.toString();  // RTKLIB rounds toe to 15 min UTC
      EXPECT_LE(std::fabs(s.toe - (g.toe + double(shift))), 450.0);
      for (double dt : {-1500.0, 0.0, 1200.0}) {
        const gnss::SatelliteState a = gnss::glonassSatelliteState(g, g.toe + dt);
        const gnss::SatelliteState b = gnss::glonassSatelliteState(s, g.toe + dt + double(shift));
        EXPECT_LT((a.pos_m - b.pos_m).norm(), 1e-3) << g.sat.toString() << " shift " << shift;
        EXPECT_NEAR(a.clockBias_s, b.clockBias_s, 1e-15);
      }
    }
  }
  // The extension covers the next day and never puts a copy next to another day's record.
  gnss::NavigationData ext = sim::makeNominalNavigation(glonassSettings(26));
  const std::size_t originals = ext.glonass.size();
  const gnss::GpsTime t0 = sim::test::testStart();
  const std::size_t added = sim::extendBySiderealDays(ext, t0, t0 + 50 * 3600.0);
  EXPECT_GT(ext.glonass.size(), originals);
  EXPECT_LE(ext.glonass.size() - originals, added);
  for (std::size_t i = originals; i < ext.glonass.size(); ++i)
    for (std::size_t j = 0; j < originals; ++j)
      if (ext.glonass[j].sat == ext.glonass[i].sat) {
        EXPECT_GT(std::fabs(ext.glonass[j].toe - ext.glonass[i].toe), 3600.0);
      }
  const gnss::EphemerisStore store(ext);
  gnss::SatelliteState st;
  EXPECT_TRUE(store.satelliteState(gnss::SatId(R, 5), t0 + 40 * 3600.0, st));
}

TEST(SimGlonass, MissingOrStaleGlonassRecordsAreInputErrors) {
  const std::string d = sim::test::scratchDir("glo_err");
  sim::NominalConstellationSettings gpsOnly = glonassSettings(1);
  gpsOnly.systems = gnss::systemBit(gnss::GnssSystem::GPS);
  sim::writeRinexNav(d + "/gps.rnx", sim::makeNominalNavigation(gpsOnly), {});
  sim::writeRinexNav(d + "/gps_glo.rnx", sim::makeNominalNavigation(glonassSettings(1)), {});
  sim::ScenarioConfig cfg;
  cfg.set("scenario.systems", "G,R");
  cfg.set("scenario.duration_s", "60");
  cfg.set("nav.files", d + "/gps.rnx");
  try {
    sim::runScenario(cfg, d + "/out1");
    FAIL() << "no error for a nav file without GLONASS";
  } catch (const gnss::InputError& e) {
    EXPECT_EQ(e.file(), d + "/gps.rnx");
    EXPECT_NE(std::string(e.what()).find("no GLONASS record"), std::string::npos) << e.what();
  }
  cfg.set("nav.files", d + "/gps_glo.rnx");
  cfg.set("scenario.start", "2023-01-09 10:00:00");  // a day after the records
  try {
    sim::runScenario(cfg, d + "/out2");
    FAIL() << "no error for GLONASS records outside the run";
  } catch (const gnss::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no GLONASS record is valid during the run"), std::string::npos) << e.what();
  }
  cfg.set("scenario.start", "2023-01-08 10:00:00");
  EXPECT_GT(sim::runScenario(cfg, d + "/out3").medianTracked, 8.0);  // the same file, in its window
  sim::ScenarioConfig badSignal;
  badSignal.set("scenario.systems", "R");
  badSignal.set("signals.glonass", "1C,5X");
  EXPECT_THROW(sim::runScenario(badSignal, d + "/out4"), gnss::InputError);
}
