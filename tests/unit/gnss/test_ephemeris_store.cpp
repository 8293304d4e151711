// EphemerisStore: selection window and nearest toe, health rules, Galileo I/NAV preference,
// duplicates, group delays, and the signal-geometry helpers.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/rinex_nav.h"
#include "test_paths.h"

using namespace gss::gnss;

namespace {

GpsTime gpst(int y, int mo, int d, int h, int mi, double s) { return GpsTime::fromCalendar({y, mo, d, h, mi, s}); }

KeplerEphemeris gpsEphemeris(int prn, const GpsTime& toe, double af0) {
  KeplerEphemeris k;
  k.sat = SatId(GnssSystem::GPS, prn);
  k.toe = k.toc = k.transmissionTime = toe;
  k.toeSow_s = toe.tow_s();
  k.sqrtA_sqrtm = 5153.6;
  k.e = 0.01;
  k.i0_rad = 0.96;
  k.af0_s = af0;  // tags which record was chosen
  return k;
}

}  // namespace

TEST(EphemerisStore, NearestToeWithinTwoHoursForGps) {
  const GpsTime t0 = gpst(2024, 6, 24, 8, 0, 0);
  NavigationData nav;
  nav.kepler = {gpsEphemeris(5, t0, 1e-3), gpsEphemeris(5, t0 + 7200, 2e-3), gpsEphemeris(5, t0 + 14400, 3e-3)};
  const EphemerisStore store(nav);
  SatelliteState s;
  const auto af0At = [&](const GpsTime& t) {
    SatelliteState st;
    return store.satelliteState(SatId(GnssSystem::GPS, 5), t, st) ? std::round(st.clockBias_s * 1e3) : -1.0;
  };
  EXPECT_EQ(af0At(t0 - 7199), 1);
  EXPECT_EQ(af0At(t0 + 3599), 1);
  EXPECT_EQ(af0At(t0 + 3601), 2);
  EXPECT_EQ(af0At(t0 + 11000), 3);
  EXPECT_EQ(af0At(t0 + 14400 + 7199), 3);
  EXPECT_EQ(af0At(t0 + 14400 + 7201), -1);  // beyond 2 h of the last toe
  EXPECT_EQ(af0At(t0 - 7201), -1);
  EXPECT_FALSE(store.satelliteState(SatId(GnssSystem::GPS, 6), t0, s));
  EXPECT_EQ(store.size(), 3u);
}

TEST(EphemerisStore, UnhealthyNearestMeansUnavailable) {
  const GpsTime t0 = gpst(2024, 6, 24, 8, 0, 0);
  NavigationData nav;
  nav.kepler = {gpsEphemeris(5, t0, 1e-3), gpsEphemeris(5, t0 + 7200, 2e-3)};
  nav.kepler[1].health = 0x3F;
  EphemerisStore store(nav);
  SatelliteState s;
  EXPECT_TRUE(store.satelliteState(SatId(GnssSystem::GPS, 5), t0 + 3000, s));
  EXPECT_FALSE(store.satelliteState(SatId(GnssSystem::GPS, 5), t0 + 7000, s));
  // QZSS: the L1C/B bit (LSB) alone does not make the satellite unusable; L1C/A (MSB) does.
  KeplerEphemeris j = gpsEphemeris(2, t0, 0);
  j.sat = SatId(GnssSystem::QZSS, 2);
  j.sqrtA_sqrtm = 6493.0;
  j.health = 1;
  KeplerEphemeris j3 = j;
  j3.sat = SatId(GnssSystem::QZSS, 3);
  j3.health = 0x20;
  NavigationData q;
  q.kepler = {j, j3};
  store.add(q);
  EXPECT_TRUE(store.satelliteState(j.sat, t0, s));
  EXPECT_FALSE(store.satelliteState(j3.sat, t0, s));
}

TEST(EphemerisStore, GalileoPrefersInavAndChecksTheRightHealthBits) {
  const GpsTime t0 = gpst(2024, 6, 24, 8, 0, 0);
  KeplerEphemeris inav = gpsEphemeris(11, t0, 1e-3);
  inav.sat = SatId(GnssSystem::Galileo, 11);
  inav.sqrtA_sqrtm = 5440.6;
  inav.message = NavMessage::INAV;
  inav.dataSources = 517;
  inav.tgd_s[0] = 1e-9;
  inav.tgd_s[1] = 2e-9;
  KeplerEphemeris fnav = inav;
  fnav.message = NavMessage::FNAV;
  fnav.dataSources = 258;
  fnav.af0_s = 2e-3;
  NavigationData nav;
  nav.kepler = {fnav, inav};
  EphemerisStore store(nav);
  SatelliteState s;
  ASSERT_TRUE(store.satelliteState(inav.sat, t0 + 60, s));
  EXPECT_NEAR(s.clockBias_s, 1e-3, 1e-6);                          // I/NAV chosen
  EXPECT_DOUBLE_EQ(store.groupDelay_s(inav.sat, '1', t0), -2e-9);  // E1 with the E5b/E1 BGD

  // I/NAV E1-B signal-health bits set (130 = E1B HS 1 + E5b HS 1, as in the Fujisawa file): use F/NAV.
  inav.health = 130;
  NavigationData nav2;
  nav2.kepler = {fnav, inav};
  EphemerisStore store2(nav2);
  ASSERT_TRUE(store2.satelliteState(inav.sat, t0, s));
  EXPECT_NEAR(s.clockBias_s, 2e-3, 1e-6);
  EXPECT_DOUBLE_EQ(store2.groupDelay_s(inav.sat, '1', t0), -1e-9);  // E1 with the E5a/E1 BGD
  const double ratio = kFreqL1_Hz / kFreqL5_Hz;
  EXPECT_DOUBLE_EQ(store2.groupDelay_s(inav.sat, '5', t0), -1e-9 * ratio * ratio);
  // F/NAV with E5a HS (16) set: nothing left.
  fnav.health = 16;
  NavigationData nav3;
  nav3.kepler = {fnav, inav};
  EXPECT_FALSE(EphemerisStore(nav3).satelliteState(inav.sat, t0, s));
  // Galileo stays valid 4 h.
  EXPECT_TRUE(store.satelliteState(inav.sat, t0 + 4 * 3600 - 1, s));
}

TEST(EphemerisStore, DuplicatesAreDroppedKeepingTheLaterTransmission) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const NavigationData nav = readRinexNav(path);
  EphemerisStore store(nav);
  const std::size_t n = store.size();
  store.add(nav);
  EXPECT_EQ(store.size(), n);
  // The file repeats some Galileo I/NAV records (same toe, a second later): one per (sat, toe, kind).
  std::set<std::tuple<int, int64_t, int>> slots;
  for (const auto& k : nav.kepler) slots.insert({k.sat.denseIndex(), k.toe.wholeSeconds(), int(k.message)});
  for (const auto& g : nav.glonass) slots.insert({g.sat.denseIndex(), g.toe.wholeSeconds(), -1});
  EXPECT_EQ(n, slots.size());
  EXPECT_LT(n, nav.kepler.size() + nav.glonass.size());
  NavigationData later;
  later.kepler = {nav.kepler.front()};
  later.kepler[0].transmissionTime += 30;
  later.kepler[0].af0_s += 1e-6;
  store.add(later);
  EXPECT_EQ(store.size(), n);
  SatelliteState s;
  ASSERT_TRUE(store.satelliteState(later.kepler[0].sat, later.kepler[0].toe, s));
  EXPECT_NEAR(s.clockBias_s - later.kepler[0].af0_s, 0.0, 1e-7);
}

TEST(EphemerisStore, GroupDelaysPerSystem) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const EphemerisStore store(readRinexNav(path));
  const GpsTime t = gpst(2024, 6, 24, 8, 22, 0);
  // G05 TGD -1.071020960808E-08 (record of toe 10:00, 1 h 38 min away)
  const SatId g05(GnssSystem::GPS, 5);
  const double tgd = -1.071020960808e-08, gamma = (kFreqL1_Hz / kFreqL2_Hz) * (kFreqL1_Hz / kFreqL2_Hz);
  EXPECT_DOUBLE_EQ(store.groupDelay_s(g05, '1', t), -tgd);
  EXPECT_NEAR(store.groupDelay_s(g05, '2', t), -gamma * tgd, 1e-20);
  EXPECT_NEAR(gamma, 1.646944444, 1e-9);  // (77/60)^2
  // C01: TGD1 -4.9e-9 (B1I, band 2), TGD2 -1e-8 (B2I, band 7), B3I reference
  const SatId c01(GnssSystem::BeiDou, 1);
  EXPECT_DOUBLE_EQ(store.groupDelay_s(c01, '2', t), 4.9e-9);
  EXPECT_DOUBLE_EQ(store.groupDelay_s(c01, '7', t), 1e-8);
  EXPECT_DOUBLE_EQ(store.groupDelay_s(c01, '6', t), 0.0);
  EXPECT_DOUBLE_EQ(store.groupDelay_s(SatId(GnssSystem::GLONASS, 1), '1', t), 0.0);
  ASSERT_TRUE(store.glonassChannel(SatId(GnssSystem::GLONASS, 1)).has_value());
  EXPECT_EQ(*store.glonassChannel(SatId(GnssSystem::GLONASS, 1)), 1);
  EXPECT_EQ(*store.glonassChannel(SatId(GnssSystem::GLONASS, 2)), -4);
  EXPECT_FALSE(store.glonassChannel(SatId(GnssSystem::GLONASS, 30)).has_value());
}

TEST(EphemerisStore, EverySatelliteOfTheObservationSpanIsServed) {
  // Spirent: all Galileo satellites (SISA 25 m, data source 263 = F/NAV clock) and all GPS ones.
  GSS_REQUIRE_DATASET(gpsNav, "sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N");
  GSS_REQUIRE_DATASET(galNav, "sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L");
  NavigationData nav = readRinexNav(gpsNav);
  readRinexNav(galNav, nav);
  const EphemerisStore store(nav);
  int gps = 0, gal = 0;
  for (SatId sat : store.satellites()) {
    SatelliteState s;
    for (double dt : {0.0, 300.0, 600.0}) {
      ASSERT_TRUE(store.satelliteState(sat, gpst(2023, 1, 8, 10, 0, 0) + dt, s)) << sat.toString();
      // GPS a ~26560 km, e < 0.03; Galileo a ~29600 km (E14/E18 on the eccentric ~28000 km orbit)
      const double r = s.pos_m.norm();
      EXPECT_TRUE(sat.sys == GnssSystem::GPS ? (r > 25.5e6 && r < 27.7e6) : (r > 23e6 && r < 33e6)) << sat.toString();
    }
    (sat.sys == GnssSystem::GPS ? gps : gal)++;
  }
  EXPECT_EQ(gps, 31);
  EXPECT_EQ(gal, 26);
  EXPECT_TRUE(store.iono().hasGpsKlobuchar);
  EXPECT_TRUE(store.iono().hasGalileoNequick);
}

TEST(EphemerisStore, NagoyaSystemsAtObservationTime) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const EphemerisStore store(readRinexNav(path));
  const GpsTime t = gpst(2024, 6, 24, 8, 22, 0);
  int served[kNumSystems] = {};
  for (SatId sat : store.satellites()) {
    SatelliteState s;
    if (store.satelliteState(sat, t, s)) ++served[int(sat.sys)];
  }
  EXPECT_GE(served[int(GnssSystem::GPS)], 8);
  EXPECT_GE(served[int(GnssSystem::GLONASS)], 5);
  EXPECT_GE(served[int(GnssSystem::Galileo)], 8);
  EXPECT_GE(served[int(GnssSystem::BeiDou)], 10);
  EXPECT_GE(served[int(GnssSystem::QZSS)], 2);  // J02 (health bit 0 only) included
  // the test satellites C56/C58 (health 1) are not
  SatelliteState s;
  EXPECT_FALSE(store.satelliteState(SatId(GnssSystem::BeiDou, 56), gpst(2024, 6, 26, 7, 0, 0), s));
}

TEST(SignalGeometry, TransmissionTimeAndSagnacRange) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const EphemerisStore store(readRinexNav(path));
  const Eigen::Vector3d rx(-3744000.0, 3575000.0, 3635000.0);  // near Nagoya
  const GpsTime rxTime = gpst(2024, 6, 24, 8, 22, 0);
  int checked = 0;
  for (SatId sat : store.satellites()) {
    SatelliteState s;
    if (!store.satelliteState(sat, rxTime, s) || (s.pos_m - rx).dot(rx) <= 0) continue;  // above the horizon
    // Build a consistent pseudorange by a fixed-point solution of the light-time equation.
    GpsTime tx = rxTime - 0.075;
    for (int i = 0; i < 10; ++i) {
      store.satelliteState(sat, tx, s);
      tx = rxTime - geometricRangeSagnac_m(s.pos_m, rx) / kSpeedOfLight_mps;
    }
    store.satelliteState(sat, tx, s);
    const double pseudorange = (rxTime - tx) * kSpeedOfLight_mps - s.clockBias_s * kSpeedOfLight_mps;
    SignalGeometry g;
    ASSERT_TRUE(computeSignalGeometry(store, sat, rxTime, pseudorange, g));
    // t_tx = t_rx - P/c - dt_sat: the geometric transmission time up to the clock drift effect
    EXPECT_NEAR(g.txTime - tx, 0.0, 1e-9) << sat.toString();
    EXPECT_LT((g.sat.pos_m - s.pos_m).norm(), 1e-5) << sat.toString();
    // Sagnac formula vs rotating the satellite into the frame of reception.
    const double tau = rxTime - g.txTime, a = kOmegaEarthGps_radps * tau;
    const Eigen::Vector3d rotated(std::cos(a) * g.sat.pos_m.x() + std::sin(a) * g.sat.pos_m.y(),
                                  -std::sin(a) * g.sat.pos_m.x() + std::cos(a) * g.sat.pos_m.y(), g.sat.pos_m.z());
    EXPECT_NEAR(geometricRangeSagnac_m(g.sat.pos_m, rx), (rotated - rx).norm(), 2e-3) << sat.toString();
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(SignalGeometry, EarthRotationRates) {
  EXPECT_EQ(earthRotationRate_radps(GnssSystem::GPS), 7.2921151467e-5);
  EXPECT_EQ(earthRotationRate_radps(GnssSystem::BeiDou), 7.292115e-5);
  EXPECT_EQ(earthRotationRate_radps(GnssSystem::GLONASS), 7.292115e-5);
}
