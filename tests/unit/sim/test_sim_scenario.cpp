// Whole scenarios: deterministic for a seed, the files read back with our own readers, the nav
// writer round-trips the orbits, and slips land where faults.csv says (with LLI when it says so).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "gss/gnss/constants.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/rinex_nav.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/sim/scenario_runner.h"
#include "gss/sim/trajectory.h"
#include "sim_test_util.h"

using namespace gss;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/** The file without its "PGM / RUN BY / DATE" lines, which carry the wall-clock time of writing. */
std::string slurpWithoutRunDate(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string line, out;
  while (std::getline(f, line))
    if (line.find("PGM / RUN BY / DATE") == std::string::npos) out += line + '\n';
  return out;
}

sim::ScenarioConfig urbanConfig(uint64_t seed) {
  sim::ScenarioConfig c;
  c.set("scenario.duration_s", "300");
  c.set("scenario.seed", std::to_string(seed));
  c.set("rover.trajectory", "city_grid");
  c.set("rover.offset_enu_m", "400,300,0");
  c.set("canyon.fraction", "0.6");
  c.set("faults.slips_per_hour", "200");
  c.set("faults.outliers_per_hour", "100");
  c.set("faults.outages_per_hour", "20");
  return c;
}

}  // namespace

TEST(SimScenario, SameSeedSameFilesOtherSeedOtherFiles) {
  const std::string a = sim::test::scratchDir("det_a"), b = sim::test::scratchDir("det_b"),
                    c = sim::test::scratchDir("det_c");
  sim::runScenario(urbanConfig(5), a);
  sim::runScenario(urbanConfig(5), b);
  sim::runScenario(urbanConfig(6), c);
  for (const char* f : {"rover.obs", "base.obs", "truth.csv", "faults.csv", "nav.rnx"}) {
    const std::string fa = slurpWithoutRunDate(a + "/" + f), fb = slurpWithoutRunDate(b + "/" + f);
    ASSERT_GT(fa.size(), 100u) << f;
    EXPECT_EQ(fa, fb) << f;
  }
  EXPECT_NE(slurp(a + "/rover.obs").substr(200), slurp(c + "/rover.obs").substr(200));
}

TEST(SimScenario, FilesReadBackWithOurReaders) {
  const std::string d = sim::test::scratchDir("readback");
  sim::ScenarioConfig cfg = urbanConfig(1);
  cfg.set("scenario.systems", "G,E,C");
  cfg.set("scenario.rate_hz", "2");
  const sim::ScenarioSummary s = sim::runScenario(cfg, d);
  EXPECT_EQ(s.epochs, 601u);
  gnss::RinexObsReader base(s.baseObs);
  EXPECT_NEAR(base.header().version, 3.04, 1e-9);
  EXPECT_EQ(base.header().obsTypes[0], (std::vector<std::string>{"C1C", "L1C", "D1C", "S1C", "C2W", "L2W", "D2W", "S2W"}));
  EXPECT_EQ(base.header().obsTypes[std::size_t(gnss::GnssSystem::BeiDou)].size(), 8u);
  gnss::ObservationEpoch ep;
  std::size_t n = 0, sats = 0;
  bool sawBeidou = false;
  gnss::GpsTime last;
  while (base.next(ep)) {
    if (n) {
      EXPECT_NEAR(ep.time - last, 0.5, 1e-9);
    }
    last = ep.time;
    ++n;
    sats += ep.satellites.size();
    for (const auto& so : ep.satellites) sawBeidou |= so.sat.sys == gnss::GnssSystem::BeiDou;
  }
  EXPECT_EQ(n, 601u);
  EXPECT_GT(double(sats) / double(n), 18.0);
  EXPECT_TRUE(sawBeidou);
  EXPECT_EQ(base.warnings().total(), 0u) << base.warnings().summary();
  gnss::RinexObsReader rover(s.roverObs);
  std::size_t nr = 0;
  while (rover.next(ep)) ++nr;
  EXPECT_EQ(nr, s.roverEpochs);
  EXPECT_LT(nr, 601u);  // outages drop epochs
  EXPECT_EQ(rover.warnings().total(), 0u) << rover.warnings().summary();
  // Truth has one line per rover epoch (outages included, they are still truth).
  sim::CsvTrajectory truth(s.truthCsv);
  EXPECT_NEAR(truth.last() - truth.first(), 300.0, 1e-9);
}

TEST(SimScenario, NavWriterRoundTripsTheOrbits) {
  const std::string d = sim::test::scratchDir("nav");
  sim::ScenarioConfig cfg;
  cfg.set("scenario.duration_s", "60");
  cfg.set("scenario.systems", "G,E,C");
  const sim::ScenarioSummary s = sim::runScenario(cfg, d);
  ASSERT_EQ(s.navFiles.size(), 1u);
  const gnss::NavigationData back = gnss::readRinexNav(s.navFiles[0]);
  EXPECT_EQ(back.warnings.total(), 0u) << back.warnings.summary();
  sim::NominalConstellationSettings ns;
  ns.systems = gnss::systemBit(gnss::GnssSystem::GPS) | gnss::systemBit(gnss::GnssSystem::Galileo) |
               gnss::systemBit(gnss::GnssSystem::BeiDou);
  ns.reference = ns.first = sim::test::testStart();
  ns.last = ns.first + 60.0;
  const gnss::NavigationData orig = sim::makeNominalNavigation(ns);
  ASSERT_EQ(back.kepler.size(), orig.kepler.size());
  const gnss::EphemerisStore a(orig), b(back);
  int checked = 0;
  for (const gnss::SatId sat : a.satellites()) {
    for (double dt : {-3000.0, 0.0, 1234.5}) {
      gnss::SatelliteState sa, sb;
      const gnss::GpsTime t = sim::test::testStart() + dt;
      ASSERT_TRUE(a.satelliteState(sat, t, sa)) << sat.toString();
      ASSERT_TRUE(b.satelliteState(sat, t, sb)) << sat.toString();
      EXPECT_LT((sa.pos_m - sb.pos_m).norm(), 1e-3) << sat.toString();  // D19.12 keeps 13 digits
      EXPECT_NEAR(sa.clockBias_s, sb.clockBias_s, 1e-12);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 72 * 3);
  // Successive records of one satellite describe one orbit: no jump at a switch of record.
  const auto& recs = orig.kepler;
  int pairs = 0;
  for (std::size_t i = 0; i + 72 < recs.size(); ++i) {
    const auto& r0 = recs[i];
    const auto& r1 = recs[i + 72];
    ASSERT_EQ(r0.sat, r1.sat);
    const gnss::GpsTime mid = r0.toe + 0.5 * (r1.toe - r0.toe);
    const gnss::SatelliteState s0 = gnss::keplerSatelliteState(r0, mid), s1 = gnss::keplerSatelliteState(r1, mid);
    EXPECT_LT((s0.pos_m - s1.pos_m).norm(), 1e-3) << r0.sat.toString();
    EXPECT_NEAR(s0.clockBias_s, s1.clockBias_s, 1e-12);
    ++pairs;
  }
  EXPECT_GT(pairs, 100);
}

namespace {
/** Phase [cycles] and LLI per (tow, sat, type) of a RINEX file. */
struct PhaseRecord {
  double cyc;
  int lli;
};
std::map<std::pair<long, std::string>, PhaseRecord> phases(const std::string& path) {
  std::map<std::pair<long, std::string>, PhaseRecord> out;
  gnss::RinexObsReader r(path);
  gnss::ObservationEpoch ep;
  while (r.next(ep))
    for (const auto& so : ep.satellites)
      for (auto* s = ep.begin(so); s != ep.end(so); ++s)
        out[{long(std::lround(ep.time.tow_s())), so.sat.toString() + "L" + s->code.toString()}] = {s->carrierPhase_cyc, s->lli};
  return out;
}
}  // namespace

TEST(SimScenario, SlipsAreInjectedWhereTheFaultListSays) {
  // Two runs with one seed, noise-free, differing only in slips: the phase difference steps by
  // the logged cycles at the logged epoch, LLI exactly where the log says.
  sim::ScenarioConfig clean;
  clean.set("scenario.duration_s", "600");
  clean.set("rover.trajectory", "loop");
  for (const char* k : {"noise.code_zenith_m", "noise.phase_zenith_m", "noise.code_multipath_m", "noise.phase_multipath_m",
                        "noise.doppler_zenith_hz"})
    clean.set(k, "0");
  sim::ScenarioConfig slipped = clean;
  slipped.set("faults.slips_per_hour", "300");
  slipped.set("faults.slip_lli_fraction", "0.5");
  const std::string a = sim::test::scratchDir("slip_a"), b = sim::test::scratchDir("slip_b");
  const sim::ScenarioSummary sa = sim::runScenario(clean, a);
  const sim::ScenarioSummary sb = sim::runScenario(slipped, b);
  ASSERT_GT(sb.slips, 20u);
  const auto pa = phases(sa.roverObs), pb = phases(sb.roverObs);
  // Parse faults.csv: gps_week,tow_s,receiver,sat,signal,kind,value,lli
  std::ifstream f(sb.faultsCsv);
  std::string line;
  int checked = 0, withLli = 0, silent = 0;
  std::map<std::string, double> cumulative;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("gps_week", 0) == 0) continue;
    std::vector<std::string> v;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) v.push_back(x);
    ASSERT_EQ(v.size(), 8u) << line;
    ASSERT_EQ(v[5], "slip") << line;
    const long tow = std::lround(std::stod(v[1]));
    const std::string key = v[3] + v[4];
    const double before = cumulative[key];
    cumulative[key] += std::stod(v[6]);
    const auto ia = pa.find({tow, key}), ib = pb.find({tow, key});
    ASSERT_TRUE(ia != pa.end() && ib != pb.end()) << line;
    EXPECT_NEAR(ib->second.cyc - ia->second.cyc, cumulative[key], 1e-3) << line;
    const auto ib0 = pb.find({tow - 1, key}), ia0 = pa.find({tow - 1, key});
    if (ib0 != pb.end() && ia0 != pa.end()) {
      EXPECT_NEAR(ib0->second.cyc - ia0->second.cyc, before, 1e-3) << line;
    }
    EXPECT_EQ(ib->second.lli & 1, v[7] == "1" ? 1 : 0) << line;
    (v[7] == "1" ? withLli : silent)++;
    ++checked;
  }
  EXPECT_EQ(std::size_t(checked), sb.slips);
  EXPECT_GT(withLli, 3);
  EXPECT_GT(silent, 3);
}

TEST(SimTrajectory, CityGridIsContinuousAndHeadingFollowsVelocity) {
  sim::CityGridSettings g;
  g.seed = 3;
  const Eigen::Vector3d start = gnss::geodeticToEcef({48.78 * gnss::kDegToRad, 9.18 * gnss::kDegToRad, 300.0});
  const sim::CityGridTrajectory traj(start, sim::test::testStart(), 1800, g);
  sim::TrajectoryState prev = traj.at(sim::test::testStart());
  int turns = 0, stops = 0;
  double lastHeading = prev.heading_rad;
  bool stopped = false;
  for (int i = 1; i <= 18000; ++i) {
    const sim::TrajectoryState s = traj.at(sim::test::testStart() + 0.1 * i);
    const double step = (s.pos_m - prev.pos_m).norm();
    EXPECT_LE(step, 0.1 * g.speed_mps + 1e-6) << i;                      // never faster than cruise
    EXPECT_NEAR(step, 0.05 * (s.speed_mps + prev.speed_mps), 0.02) << i;  // speed consistent with motion
    if (s.speed_mps > 1) {
      const Eigen::Vector3d enu = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(start)) * s.vel_mps;  // the layout frame
      EXPECT_NEAR(std::remainder(std::atan2(enu.x(), enu.y()) - s.heading_rad, 2 * gnss::kPi), 0.0, 1e-9);
    }
    if (std::fabs(std::remainder(s.heading_rad - lastHeading, 2 * gnss::kPi)) > 1.5) ++turns, lastHeading = s.heading_rad;
    if (s.speed_mps < 1e-9 && !stopped) ++stops;
    stopped = s.speed_mps < 1e-9;
    prev = s;
  }
  EXPECT_GT(turns, 5);
  EXPECT_GT(stops, 3);
}

TEST(SimTrajectory, TruthCsvInterpolatesThroughItsSamples) {
  const std::string d = sim::test::scratchDir("csv");
  {
    std::ofstream f(d + "/t.csv");
    f << "# test\n2244,36000.0,4157161.0,671329.0,4774767.0\n2244,36001.0,4157162.0,671329.0,4774767.0\n"
         "2244,36002.0,4157163.0,671329.0,4774767.0\n";
  }
  const sim::CsvTrajectory t(d + "/t.csv");
  const sim::TrajectoryState s = t.at(gnss::GpsTime::fromWeekTow(2244, 36001.5));
  EXPECT_NEAR(s.pos_m.x(), 4157162.5, 1e-6);
  EXPECT_NEAR(s.vel_mps.x(), 1.0, 1e-6);
  EXPECT_TRUE(t.covers(gnss::GpsTime::fromWeekTow(2244, 36002.0)));
  EXPECT_FALSE(t.covers(gnss::GpsTime::fromWeekTow(2244, 36002.5)));
  {
    std::ofstream f(d + "/bad.csv");
    f << "2244,36000.0,1,2,3\n2244,35999.0,1,2,3\n";
  }
  try {
    sim::CsvTrajectory bad(d + "/bad.csv");
    FAIL() << "no error for time going backwards";
  } catch (const gnss::InputError& e) {
    EXPECT_EQ(e.line(), 2u);
  }
}
