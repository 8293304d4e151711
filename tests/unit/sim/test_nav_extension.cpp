// Ephemerides reused by whole sidereal days: the shifted record reproduces the original Earth-fixed
// orbit and clock one (or n) days later, across week boundaries, for GPS, Galileo, QZSS and BeiDou
// (GEO included), and the extended store covers a day beyond the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/sim/nav_extension.h"
#include "gss/sim/scenario_runner.h"
#include "sim_test_util.h"
#include "test_paths.h"

namespace {

using namespace gss;

void expectSameOrbit(const gnss::KeplerEphemeris& k, int64_t shift_s) {
  const gnss::KeplerEphemeris s = sim::shiftKeplerEphemeris(k, shift_s);
  EXPECT_GE(s.toeSow_s, 0.0);
  EXPECT_LT(s.toeSow_s, double(gnss::kSecondsPerWeek));
  for (double dt : {-3000.0, 0.0, 1234.5, 5400.0}) {
    const gnss::GpsTime t = k.toe + dt;
    const gnss::SatelliteState a = gnss::keplerSatelliteState(k, t);
    const gnss::SatelliteState b = gnss::keplerSatelliteState(s, t + double(shift_s));
    EXPECT_LT((a.pos_m - b.pos_m).norm(), 1e-4) << k.sat.toString() << " shift " << shift_s << " dt " << dt;
    EXPECT_LT((a.vel_mps - b.vel_mps).norm(), 1e-7) << k.sat.toString();
    EXPECT_NEAR(a.clockBias_s, b.clockBias_s, 1e-15) << k.sat.toString();
  }
}

TEST(NavExtension, ShiftedRealRecordsRepeatTheEarthFixedOrbit) {
  GSS_REQUIRE_DATASET(navPath, "kinematic-5km-fujisawa-2021/SEPT2650.21P");
  const gnss::NavigationData nav = gnss::readRinexNav(navPath);
  std::set<gnss::GnssSystem> systems;
  for (const gnss::KeplerEphemeris& k : nav.kepler) {
    systems.insert(k.sat.sys);
    for (int64_t days : {1, -1, 3, 9})  // 3 and 9 days cross a week boundary forward, -1 maybe backward
      expectSameOrbit(k, days * int64_t(sim::kSiderealDayShift_s));
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GE(systems.size(), 2u);
}

TEST(NavExtension, ShiftAcrossTheWeekStartBackwards) {
  // The nominal set starts on Sunday 10:00 GPST: one day back lies in the previous GPS week.
  const gnss::NavigationData nav = sim::test::nominalNav(1);
  ASSERT_FALSE(nav.kepler.empty());
  for (const gnss::KeplerEphemeris& k : nav.kepler) {
    expectSameOrbit(k, -int64_t(sim::kSiderealDayShift_s));
    const gnss::KeplerEphemeris s = sim::shiftKeplerEphemeris(k, -int64_t(sim::kSiderealDayShift_s));
    EXPECT_GT(s.toeSow_s, k.toeSow_s);  // wrapped into the previous week
  }
}

TEST(NavExtension, ExtendedStoreCoversTheNextDay) {
  gnss::NavigationData nav = sim::test::nominalNav(2);
  const gnss::GpsTime t0 = sim::test::testStart();
  const gnss::EphemerisStore original(nav);
  const std::size_t before = nav.kepler.size();
  const std::size_t added = sim::extendBySiderealDays(nav, t0, t0 + 30 * 3600.0);
  EXPECT_EQ(nav.kepler.size(), before + added);
  EXPECT_GE(added, before);  // at least one more day
  const gnss::EphemerisStore extended(nav);
  const gnss::GpsTime dayLater = t0 + 1800.0 + sim::kSiderealDayShift_s;
  int compared = 0;
  for (const gnss::SatId sat : original.satellites()) {
    gnss::SatelliteState a, b, none;
    ASSERT_TRUE(original.satelliteState(sat, t0 + 1800.0, a)) << sat.toString();
    EXPECT_FALSE(original.satelliteState(sat, dayLater, none)) << "the original covers only 2 h";
    ASSERT_TRUE(extended.satelliteState(sat, dayLater, b)) << sat.toString();
    EXPECT_LT((a.pos_m - b.pos_m).norm(), 1e-4) << sat.toString();
    ++compared;
  }
  EXPECT_GT(compared, 20);
}

TEST(NavExtension, ScenarioRunsOnTheNextDayAndSaysSo) {
  // The Spirent nav files cover one morning; a run starting one sidereal day later has satellites
  // only with nav.extend = sidereal, and the obs header states the extension.
  GSS_REQUIRE_DATASET(gpsNav, "sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N");
  GSS_REQUIRE_DATASET(galNav, "sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L");
  auto run = [&](const std::string& extend, const std::string& dir) {
    sim::ScenarioConfig c;
    c.set("nav.files", gpsNav + "," + galNav);
    c.set("nav.extend", extend);
    c.set("scenario.systems", "G,E");
    c.set("scenario.start", "2023-01-09 09:56:04");  // 2023-01-08 10:00:00 + 86164 s
    c.set("scenario.duration_s", "120");
    return sim::runScenario(c, dir);
  };
  const std::string off = sim::test::scratchDir("ext_off"), on = sim::test::scratchDir("ext_on");
  const sim::ScenarioSummary a = run("off", off);
  const sim::ScenarioSummary b = run("sidereal", on);
  EXPECT_EQ(a.roverEpochs, 0u);
  EXPECT_EQ(b.roverEpochs, b.epochs);
  EXPECT_GE(b.medianTrackedAbove15, 8.0);
  std::ifstream obs(b.roverObs);
  std::string header, line;
  while (std::getline(obs, line) && line.find("END OF HEADER") == std::string::npos) header += line;
  EXPECT_NE(header.find("EXTENDED by"), std::string::npos);
  ASSERT_EQ(b.navFiles.size(), 1u);
  EXPECT_EQ(std::filesystem::path(b.navFiles[0]).filename(), "nav.rnx");
  sim::ScenarioConfig bad;
  bad.set("nav.extend", "weekly");
  EXPECT_THROW(sim::runScenario(bad, sim::test::scratchDir("ext_bad")), gnss::InputError);
}

}  // namespace
