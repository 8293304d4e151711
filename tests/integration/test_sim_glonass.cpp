// GLONASS simulated (`gssrtk simulate`) and solved by Debian's rnx2rtkp (RTKLIB 2.4.3, with the
// rnx2rtkp.conf the simulator writes: navsys incl. GLONASS, pos2-gloarmode=on) and by our
// `gssrtk solve --mode fbkf`: on the nominal constellation (G+R and R alone) and on the real
// broadcast GLONASS records of static-1m-nagoya-2024/base.nav, fixes > 99 % of the epochs at
// < 1 cm (GLONASS alone: < 1.5 cm, fewer satellites) against the simulator's truth. Our filter keeps
// GLONASS out of AR unless rtk.glonass_ar = on: GLONASS alone then never fixes. The graph (`--mode
// gss`, `gss-window`) with rtk.glonass_ar = on fixes the G+R case as the filter does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include <Eigen/Core>

#include "gss/gnss/time.h"
#include "test_paths.h"
#include "test_pos.h"
#include "test_process.h"

namespace {

using gss::test::shellQuote;

int run(const std::string& cmd) { return gss::test::runCommand(cmd).exitCode; }

/** Fix rate [0, 1] of the truth epochs and 3-D RMS of the fixed ones [m]. */
struct Score {
  double fix = 0, rms_m = 0;
};

/** rnx2rtkp -e output against the truth: fixed share of the truth epochs, 3-D RMS of the fixed. */
Score scoreRtklib(const std::string& pos, const std::string& truthCsv) {
  const auto truth = gss::test::readTruthCsv(truthCsv);
  std::size_t fixed = 0;
  double sum2 = 0;
  for (const auto& [t_ms, e] : gss::test::readRtklibPos(pos)) {
    const auto it = truth.find(t_ms);
    if (e.q != 1 || it == truth.end()) continue;
    ++fixed;
    sum2 += (e.pos_m - it->second).squaredNorm();
  }
  return {truth.empty() ? 0 : double(fixed) / double(truth.size()), fixed ? std::sqrt(sum2 / double(fixed)) : 1e9};
}

std::string baseXyz(const std::string& dir) {
  std::ifstream f(dir + "/base.xyz");
  double x = 0, y = 0, z = 0;
  f >> x >> y >> z;
  char b[128];
  std::snprintf(b, sizeof b, "%.4f %.4f %.4f", x, y, z);
  return b;
}

/** Simulates into a fresh folder; `extra` are further `gssrtk simulate` options. */
std::string simulate(const std::string& name, const std::string& extra) {
  const std::string d = gss::test::freshDir("gss_sim_glonass_it", name);
  const std::string cmd = shellQuote(gss::test::gssrtkExe()) + " simulate --scenario " +
                          shellQuote(gss::test::sourceDir() + "/config/scenarios/open-sky-glonass.ini") +
                          " --duration 300 --seed 1 --quiet --out-dir " + shellQuote(d) + " " + extra;
  EXPECT_EQ(run(cmd), 0) << cmd;
  return d;
}

Score rtklib(const std::string& d, const std::string& nav) {
  const std::string cmd = "rnx2rtkp -k " + shellQuote(d + "/rnx2rtkp.conf") + " -p 2 -f 2 -m 15 -v 3 -e -r " + baseXyz(d) +
                          " -c -o " + shellQuote(d + "/rtklib.pos") + " " + shellQuote(d + "/rover.obs") + " " +
                          shellQuote(d + "/base.obs") + " " + shellQuote(nav) + " 2>/dev/null";
  EXPECT_EQ(run(cmd), 0) << cmd;
  return scoreRtklib(d + "/rtklib.pos", d + "/truth.csv");
}

/** Wrong fixes counted too (gssrtk eval). */
struct OurScore : Score {
  double wrong = 0;
};

OurScore ours(const std::string& d, const std::string& nav, const std::string& systems, bool glonassAr,
              const std::string& mode = "fbkf") {
  const std::string out = d + "/ours_" + mode + "_" + (glonassAr ? "ar" : "noar") + ".pos";
  const std::string cmd = shellQuote(gss::test::gssrtkExe()) + " solve --mode " + mode + " --rover " + shellQuote(d + "/rover.obs") +
                          " --base " + shellQuote(d + "/base.obs") + " --nav " + shellQuote(nav) + " --base-pos " +
                          gss::test::basePosArg(d + "/base.xyz") + " --systems " + systems +
                          " --freqs 2 --elmask 15 --ratio 3 --set rtk.glonass_ar=" + (glonassAr ? "on" : "off") +
                          " --out " + shellQuote(out) + " >/dev/null 2>&1";
  EXPECT_EQ(run(cmd), 0) << cmd;
  const gss::test::EvalSummary e = gss::test::evalAgainstTruth(gss::test::gssrtkExe(), out, d + "/truth.csv");
  OurScore o;
  o.fix = e.fixPct / 100.0;
  o.rms_m = e.rms3d_m;
  o.wrong = e.wrong;
  return o;
}

void report(const char* what, const Score& s) {
  std::printf("[ sim-glonass ] %-40s fix %6.2f %%  3-D RMS %.1f mm\n", what, 100 * s.fix, 1000 * s.rms_m);
}

}  // namespace

TEST(SimGlonassRnx2rtkp, NominalGpsGlonassFixesWithBothSolvers) {
  GSS_REQUIRE_RNX2RTKP();
  const std::string d = simulate("nominal_gr", "");
  const Score r = rtklib(d, d + "/nav.rnx");
  report("nominal G+R rnx2rtkp -c", r);
  EXPECT_GT(r.fix, 0.99);
  EXPECT_LT(r.rms_m, 0.01);
  for (bool ar : {false, true}) {
    const Score o = ours(d, d + "/nav.rnx", "G,R", ar);
    report(ar ? "nominal G+R gssrtk fbkf glonass_ar=on" : "nominal G+R gssrtk fbkf glonass_ar=off", o);
    EXPECT_GT(o.fix, 0.99);
    EXPECT_LT(o.rms_m, 0.01);
  }
}

TEST(SimGlonassRnx2rtkp, NominalGlonassAloneFixesWithGlonassAr) {
  GSS_REQUIRE_RNX2RTKP();
  const std::string d = simulate("nominal_r", "--set scenario.systems=R");
  const Score r = rtklib(d, d + "/nav.rnx");
  report("nominal R rnx2rtkp -c", r);
  EXPECT_GT(r.fix, 0.99);
  EXPECT_LT(r.rms_m, 0.015);
  const Score on = ours(d, d + "/nav.rnx", "R", true);
  report("nominal R gssrtk fbkf glonass_ar=on", on);
  EXPECT_GT(on.fix, 0.99);
  EXPECT_LT(on.rms_m, 0.015);
  const Score off = ours(d, d + "/nav.rnx", "R", false);  // the default keeps GLONASS float
  report("nominal R gssrtk fbkf glonass_ar=off", off);
  EXPECT_EQ(off.fix, 0.0);
}

TEST(SimGlonassRnx2rtkp, RealBroadcastGlonassRecordsFix) {
  GSS_REQUIRE_RNX2RTKP();
  GSS_REQUIRE_DATASET(nav, "static-1m-nagoya-2024/base.nav");
  // The file's GLONASS records (tb 08:15 and 08:45 UTC) and GPS records overlap 08:00-09:15 GPST.
  const std::string where = "--nav " + shellQuote(nav) + " --set base.llh=35.1,136.9,50 --set 'scenario.start=2024-06-24 08:20:00'";
  for (const char* systems : {"G,R", "R"}) {
    SCOPED_TRACE(systems);
    const bool alone = std::string(systems) == "R";
    const std::string d = simulate(alone ? "nagoya_r" : "nagoya_gr", where + " --set scenario.systems=" + systems);
    const double tol_m = alone ? 0.015 : 0.01;
    const Score r = rtklib(d, nav);
    report(alone ? "Nagoya nav R rnx2rtkp -c" : "Nagoya nav G+R rnx2rtkp -c", r);
    EXPECT_GT(r.fix, 0.99);
    EXPECT_LT(r.rms_m, tol_m);
    const Score o = ours(d, nav, systems, true);
    report(alone ? "Nagoya nav R gssrtk fbkf glonass_ar=on" : "Nagoya nav G+R gssrtk fbkf glonass_ar=on", o);
    EXPECT_GT(o.fix, 0.99);
    EXPECT_LT(o.rms_m, tol_m);
  }
}

TEST(SimGlonassGraph, GraphFixesGpsGlonassAsTheFilterWithGlonassAr) {
  // Open sky G+R leaves ~5 GPS satellites above 15 deg: the graph's Q=1 rule (fixed DDs to >= 5
  // satellites) fixes nothing on GPS alone; with rtk.glonass_ar = on its GLONASS arcs (one
  // wavelength per satellite in the DD groups) resolve and it must fix as the filter does.
  const std::string d = simulate("nominal_gr_graph", "");
  const OurScore f = ours(d, d + "/nav.rnx", "G,R", true, "fbkf");
  report("nominal G+R gssrtk fbkf glonass_ar=on", f);
  for (const char* mode : {"gss", "gss-window"}) {
    SCOPED_TRACE(mode);
    const OurScore g = ours(d, d + "/nav.rnx", "G,R", true, mode);
    report((std::string("nominal G+R gssrtk ") + mode + " glonass_ar=on").c_str(), g);
    EXPECT_GE(g.fix, f.fix - 0.01);
    EXPECT_GT(g.fix, 0.99);
    EXPECT_EQ(g.wrong, 0.0);
    // gss-window's first epoch leaves the window float (~0.5 m, as before GLONASS was used).
    EXPECT_LT(g.rms_m, std::string(mode) == "gss" ? 0.01 : 0.05);
  }
}

TEST(SimGlonassRnx2rtkp, CliRejectsNavWithoutGlonass) {
  GSS_REQUIRE_DATASET(nav, "sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N");
  const std::string d = gss::test::freshDir("gss_sim_glonass_it", "no_glonass");
  const gss::test::CommandResult r = gss::test::runCommand(
      shellQuote(gss::test::gssrtkExe()) + " simulate --scenario " +
      shellQuote(gss::test::sourceDir() + "/config/scenarios/open-sky-glonass.ini") + " --nav " + shellQuote(nav) +
      " --quiet --out-dir " + shellQuote(d));
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_NE(r.output.find(nav), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no GLONASS record"), std::string::npos) << r.output;
}
