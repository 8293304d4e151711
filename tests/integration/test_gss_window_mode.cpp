// `gssrtk solve --mode gss-window` (the fixed-lag sliding-window graph) end to end on the simulated
// urban-canyon preset (seed 1, float-heavy) against its truth and the forward filter on the same
// files:
//  - window 10: 3-D RMS below the forward filter's, no wrong fix (> 10 cm), a fix rate near the
//    filter's; the closing summary names the mode and the window;
//  - window 30 (more future information per output epoch): 3-D RMS below window 10's and half the
//    forward filter's;
//  - the [gss] key window_epochs gives the same output as --window, and config/default.ini's
//    documented default (10) the same as no setting.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "test_paths.h"
#include "test_pos.h"
#include "test_process.h"

namespace {

using gss::test::shellQuote;

using Eval = gss::test::EvalSummary;
using gss::test::evaluateSolution;
using gss::test::basePosArg;

}  // namespace

TEST(GssWindowMode, SimulatedUrbanCanyonBeatsTheForwardFilter) {
  const std::string dir = gss::test::freshDir("gss_window_it", "urban");
  const std::string exe = shellQuote(gss::test::gssrtkExe());
  ASSERT_EQ(gss::test::runCommand(exe + " simulate --scenario " +
                                  shellQuote(gss::test::sourceDir() + "/config/scenarios/urban-canyon.ini") +
                                  " --seed 1 --quiet --out-dir " + shellQuote(dir))
                .exitCode,
            0);
  const std::string common = exe + " solve --rover " + shellQuote(dir + "/rover.obs") + " --base " + shellQuote(dir + "/base.obs") +
                             " --nav " + shellQuote(dir + "/nav.rnx") + " --base-pos " + basePosArg(dir + "/base.xyz") +
                             " --systems G,E --elmask 15 --ratio 3 --freqs 2 --armode continuous";
  ASSERT_EQ(gss::test::runCommand(common + " --mode forward -q --out " + shellQuote(dir + "/forward.pos")).exitCode, 0);
  const gss::test::CommandResult w10 = gss::test::runCommand(common + " --mode gss-window --window 10 --out " + shellQuote(dir + "/w10.pos"));
  ASSERT_EQ(w10.exitCode, 0) << w10.output;
  EXPECT_NE(w10.output.find("gssrtk solve: gss-window: window 10 epochs"), std::string::npos) << w10.output;
  EXPECT_NE(w10.output.find("gssrtk solve: gss-window: 892 epochs"), std::string::npos) << w10.output;
  ASSERT_EQ(gss::test::runCommand(common + " --mode gss-window --window 30 -q --out " + shellQuote(dir + "/w30.pos")).exitCode, 0);
  const Eval f = evaluateSolution(dir + "/forward.pos", dir + "/truth.csv");
  const Eval a = evaluateSolution(dir + "/w10.pos", dir + "/truth.csv");
  const Eval b = evaluateSolution(dir + "/w30.pos", dir + "/truth.csv");
  std::printf("urban canyon seed 1: forward fix %.1f %% wrong %.0f 3-D RMS %.3f m; gss-window 10: %.1f %% / %.0f / %.3f m; "
              "30: %.1f %% / %.0f / %.3f m\n",
              f.fixPct, f.wrong, f.rms3d_m, a.fixPct, a.wrong, a.rms3d_m, b.fixPct, b.wrong, b.rms3d_m);
  // Measured: forward 50.5 % / 0 / 1.898 m; window 10 49.7 % / 0 / 1.100 m; window 30 52.2 % / 0 / 0.719 m
  // (gss 48.8 % / 0 / 0.366 m, fbkf 52.6 % / 4 / 0.735 m).
  EXPECT_LT(a.rms3d_m, 0.8 * f.rms3d_m);
  EXPECT_EQ(a.wrong, 0.0) << "a fixed epoch more than 10 cm off";
  EXPECT_GT(a.fixPct, 0.85 * f.fixPct);
  EXPECT_LT(b.rms3d_m, a.rms3d_m);
  EXPECT_LT(b.rms3d_m, 0.5 * f.rms3d_m);
  EXPECT_EQ(b.wrong, 0.0);

  // The [gss] key gives the same as --window; default.ini's documented default the same as none.
  ASSERT_EQ(gss::test::runCommand(common + " --mode gss-window -q --set gss.window_epochs=30 --out " + shellQuote(dir + "/k30.pos")).exitCode, 0);
  EXPECT_EQ(gss::test::readFile(dir + "/k30.pos"), gss::test::readFile(dir + "/w30.pos"));
  ASSERT_EQ(gss::test::runCommand(common + " --mode gss-window -q --config " +
                                  shellQuote(gss::test::sourceDir() + "/config/default.ini") + " --out " +
                                  shellQuote(dir + "/ini.pos"))
                .exitCode,
            0);
  EXPECT_EQ(gss::test::readFile(dir + "/ini.pos"), gss::test::readFile(dir + "/w10.pos"));
}

TEST(GssWindowMode, SplitsSilentSameCycleSlipsTheDetectorMisses) {
  // Open sky, 600 s, six silent slips of 2-5 cycles on every band of one satellite each
  // (faults.csv), and the slip detector's GF and Doppler tests off (MW cannot see a same-cycle
  // slip): the window must split the arcs at their residual steps. Measured: 100 % fixed, 0 wrong,
  // 5 mm 3-D RMS (without the window's splitting: 10.0 % / 0 / 0.441 m).
  const std::string dir = gss::test::freshDir("gss_window_it", "slips");
  const std::string exe = shellQuote(gss::test::gssrtkExe());
  ASSERT_EQ(gss::test::runCommand(exe + " simulate --scenario " +
                                  shellQuote(gss::test::sourceDir() + "/config/scenarios/open-sky.ini") +
                                  " --seed 1 --duration 600 --set faults.slips_per_hour=24 --set faults.slip_lli_fraction=0"
                                  " --quiet --out-dir " + shellQuote(dir))
                .exitCode,
            0);
  ASSERT_NE(gss::test::readFile(dir + "/faults.csv").find(",slip,"), std::string::npos);
  const gss::test::CommandResult r = gss::test::runCommand(
      exe + " solve --rover " + shellQuote(dir + "/rover.obs") + " --base " + shellQuote(dir + "/base.obs") + " --nav " +
      shellQuote(dir + "/nav.rnx") + " --base-pos " + basePosArg(dir + "/base.xyz") +
      " --systems G,E --elmask 15 --ratio 3 --freqs 2 --armode continuous --set rtk.slip_gf=0 --set rtk.slip_doppler=0"
      " --mode gss-window --window 10 --out " + shellQuote(dir + "/w10.pos"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.find(" 0 arcs split"), std::string::npos) << r.output;
  const Eval e = evaluateSolution(dir + "/w10.pos", dir + "/truth.csv");
  EXPECT_EQ(e.wrong, 0.0);
  EXPECT_GT(e.fixPct, 95.0);
  EXPECT_LT(e.rms3d_m, 0.02);
}
