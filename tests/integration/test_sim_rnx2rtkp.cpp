// The simulator's open-sky scenario through Debian's rnx2rtkp (RTKLIB 2.4.3): SPP within a few
// metres of the exact truth, RTK (-c) fixed > 95 % of epochs at cm level. Also the CLI's degrade
// mode on the Spirent rover and its error handling. Uses the gssrtk CLI (`gssrtk simulate`).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "gss/gnss/geodesy.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/gnss/time.h"
#include "test_paths.h"
#include "test_pos.h"
#include "test_process.h"

namespace fs = std::filesystem;

namespace {

int run(const std::string& cmd) { return gss::test::runCommand(cmd).exitCode; }

std::string workDir(const std::string& name) { return gss::test::freshDir("gss_sim_it", name); }

using gss::test::readRtklibPos;
using gss::test::readTruthCsv;

std::string simulate() { return gss::test::gssrtkExe() + " simulate"; }
bool simulateAvailable() { return run(simulate() + " --help") == 0; }

std::string baseArg(const std::string& dir) {
  std::ifstream f(dir + "/base.xyz");
  double x, y, z;
  f >> x >> y >> z;
  char b[128];
  std::snprintf(b, sizeof b, "%.4f %.4f %.4f", x, y, z);
  return b;
}

}  // namespace

TEST(SimRnx2rtkp, OpenSkySppAndRtk) {
  GSS_REQUIRE_RNX2RTKP();
  ASSERT_TRUE(simulateAvailable()) << "gssrtk simulate is not available (main.cpp wiring)";
  const std::string d = workDir("open_sky");
  ASSERT_EQ(run(simulate() + " --scenario " + gss::test::sourceDir() + "/config/scenarios/open-sky.ini --duration 600 --seed 3 --quiet --out-dir " + d), 0);
  const auto truth = readTruthCsv(d + "/truth.csv");
  ASSERT_EQ(truth.size(), 601u);
  // SPP: broadcast atmosphere (which is the simulated truth here) and our 0.25 m code noise.
  ASSERT_EQ(run("rnx2rtkp -k " + d + "/rnx2rtkp.conf -p 0 -m 15 -e -o " + d + "/spp.pos " + d + "/rover.obs " + d + "/nav.rnx"), 0);
  const auto spp = readRtklibPos(d + "/spp.pos");
  ASSERT_GT(spp.size(), 590u);
  double sum2 = 0, worst = 0;
  for (const auto& [t, s] : spp) {
    ASSERT_TRUE(truth.count(t)) << t;
    const double e = (s.pos_m - truth.at(t)).norm();
    sum2 += e * e, worst = std::max(worst, e);
  }
  EXPECT_LT(std::sqrt(sum2 / double(spp.size())), 2.0);
  EXPECT_LT(worst, 6.0);
  // RTK, combined forward-backward.
  ASSERT_EQ(run("rnx2rtkp -k " + d + "/rnx2rtkp.conf -p 2 -f 2 -m 15 -v 3 -e -r " + baseArg(d) + " -c -o " + d + "/rtk.pos " +
                d + "/rover.obs " + d + "/base.obs " + d + "/nav.rnx"),
            0);
  const auto rtk = readRtklibPos(d + "/rtk.pos");
  std::size_t fixed = 0;
  double fixSum2 = 0;
  for (const auto& [t, s] : rtk) {
    if (s.q != 1 || !truth.count(t)) continue;
    ++fixed;
    fixSum2 += (s.pos_m - truth.at(t)).squaredNorm();
  }
  EXPECT_GT(double(fixed) / double(truth.size()), 0.95);
  ASSERT_GT(fixed, 0u);
  EXPECT_LT(std::sqrt(fixSum2 / double(fixed)), 0.02);
}

TEST(SimRnx2rtkp, DegradeSpirentRoverWritesReadableFileAndFaults) {
  GSS_REQUIRE_DATASET(rover, "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs");
  GSS_REQUIRE_DATASET(truth, "sim-spirent-stuttgart-2023/truth-dynamic.csv");
  GSS_REQUIRE_DATASET(gpsNav, "sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N");
  GSS_REQUIRE_DATASET(galNav, "sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L");
  ASSERT_TRUE(simulateAvailable()) << "gssrtk simulate is not available (main.cpp wiring)";
  const std::string d = workDir("degrade");
  ASSERT_EQ(run(simulate() + " --degrade " + rover + " --truth " + truth + " --nav " + gpsNav + " " + galNav +
                " --scenario " + gss::test::sourceDir() + "/config/scenarios/urban-canyon.ini --quiet --out-dir " + d),
            0);
  gss::gnss::RinexObsReader in(rover), out(d + "/Rover-dynamic_MO_Spirent.obs");
  gss::gnss::ObservationEpoch a, b;
  std::size_t nIn = 0, nOut = 0, satsIn = 0, satsOut = 0;
  while (in.next(a)) ++nIn, satsIn += a.satellites.size();
  while (out.next(b)) ++nOut, satsOut += b.satellites.size();
  EXPECT_EQ(nIn, 601u);
  EXPECT_GT(nOut, 500u);
  EXPECT_LE(nOut, nIn);
  EXPECT_LT(double(satsOut), 0.9 * double(satsIn));  // canyon masking removed satellites
  std::ifstream f(d + "/faults.csv");
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_NE(ss.str().find(",slip,"), std::string::npos);
  EXPECT_NE(ss.str().find(",lock_loss,"), std::string::npos);
  EXPECT_NE(ss.str().find(",canyon_start,"), std::string::npos);
}

TEST(SimRnx2rtkp, CliErrors) {
  ASSERT_TRUE(simulateAvailable()) << "gssrtk simulate is not available (main.cpp wiring)";
  const std::string d = workDir("errors");
  EXPECT_EQ(run(simulate() + " --out-dir " + d), 2);                          // no scenario
  EXPECT_EQ(run(simulate() + " --scenario x.ini --bogus 1 --out-dir " + d), 2);  // unknown option
  EXPECT_EQ(run(simulate() + " --scenario /nonexistent.ini --out-dir " + d), 3);
  std::ofstream(d + "/bad.ini") << "[scenario]\nrate_hz = fast\n";
  EXPECT_EQ(run(simulate() + " --scenario " + d + "/bad.ini --out-dir " + d), 3);
}
