// Broadcast orbit evaluation: hand-computed Keplerian cases, the GLONASS ICD worked example, and
// consistency checks on the real navigation files (velocity vs position difference, continuity at
// ephemeris switches, BeiDou GEO stationarity).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdio>
#include <map>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/rinex_nav.h"
#include "test_paths.h"

using namespace gss::gnss;

namespace {

KeplerEphemeris circularEquatorial(GnssSystem sys, double a_m) {
  KeplerEphemeris k;
  k.sat = SatId(sys, 7);
  k.toe = k.toc = GpsTime::fromWeekTow(2300, 100000.0);
  k.toeSow_s = 100000.0;
  k.sqrtA_sqrtm = std::sqrt(a_m);
  return k;
}

double wrapPi(double a) { return std::remainder(a, 2 * kPi); }

}  // namespace

TEST(KeplerOrbit, CircularEquatorialRadiusAndRate) {
  const double a = 26560e3;
  KeplerEphemeris k = circularEquatorial(GnssSystem::GPS, a);
  k.m0_rad = 0.3;
  k.omega_rad = 0.2;
  k.omega0_rad = 1.0;
  const double n = std::sqrt(kGmGps / (a * a * a));
  for (double tk : {-3600.0, 0.0, 1234.5, 7200.0}) {
    const SatelliteState s = keplerSatelliteState(k, k.toe + tk);
    EXPECT_NEAR(s.pos_m.norm(), a, 1e-6);
    EXPECT_NEAR(s.pos_m.z(), 0.0, 1e-6);
    // ECEF longitude = Omega0 - omega_e toe + (omega + M0) + (n - omega_e) tk
    const double expected = 1.0 - kOmegaEarthGps_radps * 100000.0 + 0.2 + 0.3 + (n - kOmegaEarthGps_radps) * tk;
    EXPECT_NEAR(wrapPi(std::atan2(s.pos_m.y(), s.pos_m.x()) - expected), 0.0, 1e-12);
    // ECEF speed a (n - omega_e), tangential
    EXPECT_NEAR(s.vel_mps.norm(), a * (n - kOmegaEarthGps_radps), 1e-6);
    EXPECT_NEAR(s.vel_mps.dot(s.pos_m), 0.0, 1e-3);
    EXPECT_DOUBLE_EQ(s.clockBias_s, 0.0);  // e = 0: no relativistic term
  }
}

TEST(KeplerOrbit, EccentricOrbitSolvesKeplersEquation) {
  const double a = 29600e3, e = 0.1;
  KeplerEphemeris k = circularEquatorial(GnssSystem::Galileo, a);
  k.e = e;
  k.m0_rad = 2.0;
  const double n = std::sqrt(kGmGalileo / (a * a * a));
  for (double tk : {0.0, 1000.0, 5000.0}) {
    const SatelliteState s = keplerSatelliteState(k, k.toe + tk);
    // r = a (1 - e cos E) and the sign of sin E from the radial rate; then M = E - e sin E.
    const double cosE = (1.0 - s.pos_m.norm() / a) / e;
    const double sinE = std::copysign(std::sqrt(std::max(0.0, 1 - cosE * cosE)), s.vel_mps.dot(s.pos_m));
    const double E = std::atan2(sinE, cosE);
    EXPECT_NEAR(wrapPi(E - e * sinE - (2.0 + n * tk)), 0.0, 1e-7);  // limited by acos near E=0/pi
    // relativistic term F e sqrtA sinE, F from the Galileo GM
    const double f = -2.0 * std::sqrt(kGmGalileo) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
    EXPECT_NEAR(s.clockBias_s, f * e * std::sqrt(a) * std::sin(E), 1e-15);
  }
}

TEST(KeplerOrbit, ClockPolynomialAndRelativisticTerm) {
  KeplerEphemeris k = circularEquatorial(GnssSystem::GPS, 5153.6 * 5153.6);
  k.af0_s = 1.5e-4;
  k.af1_sps = -2.0e-11;
  k.af2_sps2 = 1.0e-18;
  k.toc = k.toe - 600.0;
  const SatelliteState s0 = keplerSatelliteState(k, k.toe + 1000.0);
  const double dt = 1600.0;
  EXPECT_NEAR(s0.clockBias_s, 1.5e-4 - 2.0e-11 * dt + 1.0e-18 * dt * dt, 1e-18);
  EXPECT_NEAR(s0.clockDrift_sps, -2.0e-11 + 2e-18 * dt, 1e-22);

  // e = 0.01 at E = 90 deg (M = pi/2 - e): dt_r = F e sqrtA = -4.442807633e-10 * 0.01 * 5153.6 = -22.9 ns
  k.af0_s = k.af1_sps = k.af2_sps2 = 0;
  k.e = 0.01;
  k.m0_rad = kPi / 2 - 0.01;
  const SatelliteState s = keplerSatelliteState(k, k.toe);
  EXPECT_NEAR(s.clockBias_s, -4.442807633e-10 * 0.01 * 5153.6, 1e-16);
  EXPECT_NEAR(s.clockBias_s * 1e9, -22.9, 0.05);
}

TEST(GlonassOrbit, IcdCdmaAppendixJExample) {
  // GLONASS CDMA ICD (2016) appendix J.2: tb = 11700 s, state in PZ-90 [km, km/s, km/s^2];
  // at ti = 12300 s the ICD gives 7523.174853, -10506.962176, 21999.239866 km (simplified
  // algorithm with the broadcast accelerations). Our ECEF integration of the same model agrees
  // to ~1 m (the ICD integrates in an inertial frame and uses slightly different constants).
  GlonassEphemeris g;
  g.sat = SatId(GnssSystem::GLONASS, 1);
  g.toe = GpsTime::fromWeekTow(1700, 11700.0);
  g.pos_m = Eigen::Vector3d(7003.008789, -12206.626953, 21280.765625) * 1e3;
  g.vel_mps = Eigen::Vector3d(0.7835417, 2.8042530, 1.3525150) * 1e3;
  g.acc_mps2 = Eigen::Vector3d(0.0, 1.7e-9, -5.41e-9) * 1e3;
  const SatelliteState s = glonassSatelliteState(g, g.toe + 600.0);
  const Eigen::Vector3d icdPos = Eigen::Vector3d(7523.174853, -10506.962176, 21999.239866) * 1e3;
  const Eigen::Vector3d icdVel = Eigen::Vector3d(0.950126007, 2.855687825, 1.040679862) * 1e3;
  std::printf("GLONASS ICD example: |dpos| = %.3f m, |dvel| = %.4f m/s\n", (s.pos_m - icdPos).norm(),
              (s.vel_mps - icdVel).norm());
  EXPECT_LT((s.pos_m - icdPos).norm(), 1.5);
  EXPECT_LT((s.vel_mps - icdVel).norm(), 5e-3);
  // Integrating back returns to the broadcast state.
  GlonassEphemeris back = g;
  back.toe = g.toe + 600.0;
  back.pos_m = s.pos_m;
  back.vel_mps = s.vel_mps;
  const SatelliteState b = glonassSatelliteState(back, g.toe);
  EXPECT_LT((b.pos_m - g.pos_m).norm(), 1e-3);
}

TEST(GlonassOrbit, ClockIsMinusTauNPlusGammaDt) {
  GlonassEphemeris g;
  g.pos_m = Eigen::Vector3d(25500e3, 0, 0);
  g.vel_mps = Eigen::Vector3d(0, 3950, 0);
  g.tauN_s = 8.934084326029e-05;  // RINEX "SV clock bias" (= -TauN)
  g.gammaN = 9.094947017729e-13;
  const SatelliteState s = glonassSatelliteState(g, g.toe + 900.0);
  EXPECT_DOUBLE_EQ(s.clockBias_s, 8.934084326029e-05 + 9.094947017729e-13 * 900.0);
}

namespace {

NavigationData loadNav(const std::string& path) { return readRinexNav(path); }

Eigen::Vector3d numericalVelocity(const std::function<SatelliteState(const GpsTime&)>& f, const GpsTime& t) {
  const double h = 0.5;
  return (f(t + h).pos_m - f(t - h).pos_m) / (2 * h);
}

}  // namespace

TEST(RealEphemerides, VelocityMatchesPositionDifference) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const NavigationData nav = loadNav(path);
  double worst = 0;
  for (const auto& k : nav.kepler) {
    for (double dt : {-3000.0, 900.0}) {
      const GpsTime t = k.toe + dt;
      const auto f = [&k](const GpsTime& tt) { return keplerSatelliteState(k, tt); };
      const double err = (f(t).vel_mps - numericalVelocity(f, t)).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-3) << k.sat.toString();
      // drift = d(clock)/dt
      const double numDrift = (f(t + 0.5).clockBias_s - f(t - 0.5).clockBias_s);
      EXPECT_NEAR(f(t).clockDrift_sps, numDrift, 1e-15) << k.sat.toString();
    }
  }
  for (const auto& g : nav.glonass) {
    const GpsTime t = g.toe + 700.0;
    const auto f = [&g](const GpsTime& tt) { return glonassSatelliteState(g, tt); };
    const double err = (f(t).vel_mps - numericalVelocity(f, t)).norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-3) << g.sat.toString();
  }
  std::printf("worst |v - dr/dt| = %.2e m/s\n", worst);
}

namespace {

struct Continuity {
  double worstPos_m = 0, worstClock_m = 0;
  int pairs = 0;
};

/** Consecutive healthy ephemerides of a satellite (same message kind, toes at most maxGap apart)
 *  evaluated at the mid-point, where the store switches from one to the other. */
std::map<char, Continuity> continuityAtSwitch(const NavigationData& nav) {
  std::map<char, Continuity> out;
  std::map<std::pair<int, int>, std::vector<const KeplerEphemeris*>> bySat;
  for (const auto& k : nav.kepler)
    if ((k.health & (k.sat.sys == GnssSystem::QZSS ? 0x3E : ~0)) == 0) bySat[{k.sat.denseIndex(), int(k.message)}].push_back(&k);
  for (auto& [key, v] : bySat) {
    std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->toe < b->toe; });
    for (std::size_t i = 1; i < v.size(); ++i) {
      const double gap = v[i]->toe - v[i - 1]->toe;
      if (gap <= 0 || gap > 7260.0) continue;  // mid-point within ~1 h of both toes
      const GpsTime mid = v[i - 1]->toe + gap / 2;
      const SatelliteState a = keplerSatelliteState(*v[i - 1], mid), b = keplerSatelliteState(*v[i], mid);
      Continuity& c = out[systemLetter(v[i]->sat.sys)];
      c.worstPos_m = std::max(c.worstPos_m, (a.pos_m - b.pos_m).norm());
      c.worstClock_m = std::max(c.worstClock_m, std::fabs(a.clockBias_s - b.clockBias_s) * kSpeedOfLight_mps);
      ++c.pairs;
    }
  }
  std::map<int, std::vector<const GlonassEphemeris*>> glo;
  for (const auto& g : nav.glonass)
    if (g.health == 0) glo[g.sat.denseIndex()].push_back(&g);
  for (auto& [key, v] : glo) {
    std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->toe < b->toe; });
    for (std::size_t i = 1; i < v.size(); ++i) {
      const double gap = v[i]->toe - v[i - 1]->toe;
      if (gap <= 0 || gap > 3600.0) continue;
      const GpsTime mid = v[i - 1]->toe + gap / 2;
      const SatelliteState a = glonassSatelliteState(*v[i - 1], mid), b = glonassSatelliteState(*v[i], mid);
      Continuity& c = out['R'];
      c.worstPos_m = std::max(c.worstPos_m, (a.pos_m - b.pos_m).norm());
      c.worstClock_m = std::max(c.worstClock_m, std::fabs(a.clockBias_s - b.clockBias_s) * kSpeedOfLight_mps);
      ++c.pairs;
    }
  }
  return out;
}

void checkContinuity(const std::string& path, const std::map<char, double>& posLimit_m) {
  const auto result = continuityAtSwitch(loadNav(path));
  for (const auto& [sys, c] : result) {
    std::printf("%s %c: %d pairs, worst |dpos| %.2f m, worst |dclock| %.2f m\n", path.c_str(), sys, c.pairs,
                c.worstPos_m, c.worstClock_m);
    const auto lim = posLimit_m.find(sys);
    ASSERT_NE(lim, posLimit_m.end()) << sys;
    EXPECT_GT(c.pairs, 0);
    EXPECT_LT(c.worstPos_m, lim->second) << sys;
  }
  for (const auto& [sys, lim] : posLimit_m) EXPECT_TRUE(result.count(sys)) << "no pairs for " << sys;
}

}  // namespace

TEST(RealEphemerides, ContinuityAtSwitchNagoya) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  // (one record per GPS, BeiDou and QZSS satellite in this file: no pairs for them)
  checkContinuity(path, {{'E', 5.0}, {'R', 20.0}});
}

TEST(RealEphemerides, ContinuityAtSwitchFujisawa) {
  GSS_REQUIRE_DATASET(path, "kinematic-5km-fujisawa-2021/SEPT2650.21P");
  checkContinuity(path, {{'G', 5.0}, {'E', 5.0}, {'J', 5.0}});
}

TEST(RealEphemerides, ContinuityAtSwitchGeonet2005) {
  GSS_REQUIRE_DATASET(path, "static-3km-geonet-2005/07590920.05n");
  // 2005 Block IIA/IIR broadcast orbits: consecutive uploads differ by up to ~7 m.
  checkContinuity(path, {{'G', 8.0}});
}

TEST(RealEphemerides, BeidouGeoIsGeostationary) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const NavigationData nav = loadNav(path);
  // GEO: radius ~42164 km, latitude within the few-degree inclination, longitude fixed to a
  // fraction of a degree; the inclined-GEO figure-eight moves it < r omega_e i ~ 150 m/s.
  int checked = 0;
  for (const auto& k : nav.kepler) {
    if (!isBeidouGeo(k.sat) || k.health != 0) continue;
    double lonMin = 1e9, lonMax = -1e9, vMax = 0;
    for (double dt = -7200; dt <= 7200; dt += 600) {
      const SatelliteState s = keplerSatelliteState(k, k.toe + dt);
      EXPECT_NEAR(s.pos_m.norm(), 42164e3, 50e3) << k.sat.toString();
      const double lat = std::asin(s.pos_m.z() / s.pos_m.norm()) * kRadToDeg;
      const double lon = std::atan2(s.pos_m.y(), s.pos_m.x()) * kRadToDeg;
      EXPECT_LT(std::fabs(lat), 3.0) << k.sat.toString();
      lonMin = std::min(lonMin, lon), lonMax = std::max(lonMax, lon), vMax = std::max(vMax, s.vel_mps.norm());
    }
    const SatelliteState s0 = keplerSatelliteState(k, k.toe - 1800.0), s1 = keplerSatelliteState(k, k.toe + 1800.0);
    std::printf("%s: lon %.3f..%.3f deg, max |v| %.1f m/s, 1 h motion %.1f km\n", k.sat.toString().c_str(), lonMin, lonMax,
                vMax, (s1.pos_m - s0.pos_m).norm() / 1e3);
    EXPECT_LT(lonMax - lonMin, 0.5) << k.sat.toString();
    EXPECT_LT(vMax, 200.0) << k.sat.toString();
    EXPECT_LT((s1.pos_m - s0.pos_m).norm(), 600e3) << k.sat.toString();
    ++checked;
  }
  EXPECT_GE(checked, 5);
}
