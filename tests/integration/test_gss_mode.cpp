// `gssrtk solve --mode gss` (the global factor graph) end to end, against our fbkf on the same files:
//  - a clean shared dataset (Nagoya 1 m static): every epoch fixed as fbkf, and the fixed epochs
//    within 2 mm (3-D) of fbkf's fixed epochs, no wrong fix against the surveyed truth;
//  - the simulated urban-canyon preset (seed 1) against its truth: 3-D RMS below 0.65x fbkf's, no
//    wrong fix (> 10 cm), fix rate at least fbkf's; seed 19: its lone fixed epochs left float;
//  - the degraded Spirent drive (seed 1, shared data): 3-D RMS below 0.4x fbkf's, fewer wrong fixes,
//    fix rate at least fbkf's;
//  - the canyon in 3 segments (gss.segment_epochs) as accurate as one graph, the same file for 1 and
//    2 workers;
//  - config/default.ini documents every [gss] key with its default: loading it changes nothing;
//  - bad gss-window window lengths (--window, [gss] window_epochs) and bad segment keys are usage
//    errors (exit 2); the window mode itself is tested in test_gss_window_mode.cpp.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <Eigen/Core>

#include "test_paths.h"
#include "test_pos.h"
#include "test_process.h"

namespace fs = std::filesystem;

namespace {

using Track = gss::test::PosTrack;

using gss::test::shellQuote;

int run(const std::string& command) { return gss::test::runCommand(command).exitCode; }

std::string workDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gss_gssmode_it_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d.string();
}

/** Simulates the urban-canyon preset (seed 1 unless given) into `dir`; returns `gssrtk solve` on its
 *  files with the harness's settings (no --mode, no --out). */
std::string simulatedCanyonSolve(const std::string& dir, int seed = 1) {
  const std::string exe = shellQuote(gss::test::gssrtkExe());
  EXPECT_EQ(run(exe + " simulate --scenario " + shellQuote(gss::test::sourceDir() + "/config/scenarios/urban-canyon.ini") +
                " --seed " + std::to_string(seed) + " --quiet --out-dir " + shellQuote(dir)),
            0);
  return exe + " solve --rover " + shellQuote(dir + "/rover.obs") + " --base " + shellQuote(dir + "/base.obs") + " --nav " +
         shellQuote(dir + "/nav.rnx") + " --base-pos " + gss::test::basePosArg(dir + "/base.xyz") +
         " --systems G,E --elmask 15 --ratio 3 --freqs 2 --armode continuous";
}

using Eval = gss::test::EvalSummary;
using gss::test::evaluateSolution;
using gss::test::basePosArg;

}  // namespace

TEST(GssMode, CleanStaticDatasetMatchesFbkfFixes) {
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  GSS_REQUIRE_DATASET(base, "static-1m-nagoya-2024/base.obs");
  GSS_REQUIRE_DATASET(nav, "static-1m-nagoya-2024/base.nav");
  GSS_REQUIRE_DATASET(bxyz, "static-1m-nagoya-2024/base.xyz");
  GSS_REQUIRE_DATASET(truth, "static-1m-nagoya-2024/truth.xyz");
  const std::string dir = workDir("nagoya");
  const std::string common = shellQuote(gss::test::gssrtkExe()) + " solve --rover " + shellQuote(rover) + " --base " + shellQuote(base) +
                             " --nav " + shellQuote(nav) + " --base-pos " + basePosArg(bxyz) +
                             " --systems G,E,J --elmask 15 --ratio 3 --freqs 2";
  ASSERT_EQ(run(common + " --mode fbkf --out " + shellQuote(dir + "/fbkf.pos")), 0);
  ASSERT_EQ(run(common + " --mode gss --out " + shellQuote(dir + "/gss.pos")), 0);
  const Track f = gss::test::readGssPos(dir + "/fbkf.pos"), g = gss::test::readGssPos(dir + "/gss.pos");
  ASSERT_GT(g.size(), 250u);
  EXPECT_EQ(g.size(), f.size());
  std::size_t both = 0, gFixed = 0, fFixed = 0;
  double sum2 = 0, worst = 0;
  for (const auto& [t, e] : g) {
    gFixed += e.q == 1;
    const auto it = f.find(t);
    if (it == f.end()) continue;
    fFixed += it->second.q == 1;
    if (e.q != 1 || it->second.q != 1) continue;
    const double d = (e.pos_m - it->second.pos_m).norm();
    sum2 += d * d;
    worst = std::max(worst, d);
    ++both;
  }
  EXPECT_GE(gFixed, fFixed);
  ASSERT_GT(both, 250u);
  EXPECT_LT(std::sqrt(sum2 / double(both)), 0.002) << "gss vs fbkf fixed epochs, 3-D RMS difference";
  EXPECT_LT(worst, 0.005);
  const Eval ev = evaluateSolution(dir + "/gss.pos", truth);
  EXPECT_EQ(ev.wrong, 0.0);
  EXPECT_LT(ev.rms3d_m, 0.01);

  // Loading config/default.ini (every [gss] key at its default) changes nothing.
  ASSERT_EQ(run(common + " --mode gss --config " + shellQuote(gss::test::sourceDir() + "/config/default.ini") + " --out " +
                shellQuote(dir + "/gss_ini.pos")),
            0);
  EXPECT_EQ(gss::test::readFile(dir + "/gss_ini.pos"), gss::test::readFile(dir + "/gss.pos"));
  // An unknown [gss] key is a usage error, and so is a window shorter than 3 epochs.
  EXPECT_EQ(run(common + " --mode gss --set gss.no_such_key=1 --out " + shellQuote(dir + "/x.pos")), 2);
  EXPECT_EQ(run(common + " --mode gss-window --window 2 --out " + shellQuote(dir + "/x.pos")), 2);
  EXPECT_EQ(run(common + " --mode gss-window --set gss.window_epochs=2.5 --out " + shellQuote(dir + "/x.pos")), 2);
  // Segments: 0 or >= 100 epochs (thousands of tiny graphs would crawl), whole numbers.
  EXPECT_EQ(run(common + " --mode gss --set gss.segment_epochs=99 --out " + shellQuote(dir + "/x.pos")), 2);
  EXPECT_EQ(run(common + " --mode gss --set gss.segment_epochs=7200.5 --out " + shellQuote(dir + "/x.pos")), 2);
  EXPECT_EQ(run(common + " --mode gss --set gss.segment_overlap=-1 --out " + shellQuote(dir + "/x.pos")), 2);
  EXPECT_EQ(run(common + " --mode gss --set gss.segment_threads=0 --out " + shellQuote(dir + "/x.pos")), 2);
  // Label runs: whole numbers from 1.
  EXPECT_EQ(run(common + " --mode gss --set gss.fixed_min_run=0 --out " + shellQuote(dir + "/x.pos")), 2);
  EXPECT_EQ(run(common + " --mode gss --set gss.fixed_min_run=2.5 --out " + shellQuote(dir + "/x.pos")), 2);
  EXPECT_FALSE(fs::exists(dir + "/x.pos"));
}

TEST(GssMode, SimulatedUrbanCanyonBeatsFbkf) {
  const std::string dir = workDir("urban");
  const std::string common = simulatedCanyonSolve(dir);
  ASSERT_EQ(run(common + " --mode fbkf --out " + shellQuote(dir + "/fbkf.pos")), 0);
  ASSERT_EQ(run(common + " --mode gss --out " + shellQuote(dir + "/gss.pos")), 0);
  const Eval f = evaluateSolution(dir + "/fbkf.pos", dir + "/truth.csv");
  const Eval g = evaluateSolution(dir + "/gss.pos", dir + "/truth.csv");
  std::printf("urban canyon seed 1: fbkf fix %.1f %% wrong %.0f 3-D RMS %.3f m; gss fix %.1f %% wrong %.0f 3-D RMS %.3f m\n",
              f.fixPct, f.wrong, f.rms3d_m, g.fixPct, g.wrong, g.rms3d_m);
  // Measured: fbkf 52.6 % / 4 wrong / 0.735 m, gss 54.8 % / 0 / 0.398 m (integer clusters and the
  // filter's fixes as hypotheses: 48.8 % before; adaptive white jerk from 0.1 / 0.01).
  EXPECT_LT(g.rms3d_m, 0.65 * f.rms3d_m);
  EXPECT_EQ(g.wrong, 0.0) << "a fixed epoch more than 10 cm off";
  EXPECT_GE(g.fixPct, f.fixPct) << "the graph fixes at least what the filter fixes";
}

TEST(GssMode, LoneFixedEpochsBetweenFloatOnesAreNotLabelledFixed) {
  // Canyon seed 19 (outside the seeds 1-10 the defaults were tuned on): an NLOS onset on five
  // satellites without LLI bends 36320-36326 s by up to 19 cm; two lone epochs in it (36321, 36323)
  // pass every other label rule. gss.fixed_min_run 2 leaves them float. Measured: 51.6 % / 2 wrong
  // with 1, 50.3 % / 0 with 2 (12 lone epochs).
  const std::string dir = workDir("canyon19");
  const std::string common = simulatedCanyonSolve(dir, 19);
  ASSERT_EQ(run(common + " --mode gss --out " + shellQuote(dir + "/gss.pos")), 0);
  ASSERT_EQ(run(common + " --mode gss --set gss.fixed_min_run=1 --out " + shellQuote(dir + "/lone.pos")), 0);
  const Eval g = evaluateSolution(dir + "/gss.pos", dir + "/truth.csv");
  const Eval lone = evaluateSolution(dir + "/lone.pos", dir + "/truth.csv");
  std::printf("urban canyon seed 19: fixed_min_run 2 fix %.1f %% wrong %.0f; 1 fix %.1f %% wrong %.0f\n", g.fixPct, g.wrong,
              lone.fixPct, lone.wrong);
  EXPECT_EQ(g.wrong, 0.0) << "a fixed epoch more than 10 cm off";
  EXPECT_GT(lone.wrong, 0.0) << "the case no longer has lone wrong fixes: it does not test the rule any more";
  EXPECT_LT(g.fixPct, lone.fixPct);
  EXPECT_GT(g.fixPct, lone.fixPct - 3.0) << "the rule removes lone epochs, not fixed stretches";
}

TEST(GssMode, SegmentedCanyonAgreesWithOneGraph) {
  // The canyon's 892 epochs in 3 segments of ~300 (gss.segment_epochs; 150 epochs of overlap),
  // solved alongside the filter by 1 and by 2 workers: byte-identical files, and the accuracy of one
  // graph. Measured: one graph 55.5 % / 0 wrong / 0.375 m, 3 segments 55.6 % / 0 / 0.370 m.
  const std::string dir = workDir("segments");
  const std::string common = simulatedCanyonSolve(dir) + " --mode gss --quiet";
  const std::string segments = " --set gss.segment_epochs=300 --set gss.segment_overlap=150";
  ASSERT_EQ(run(common + " --out " + shellQuote(dir + "/one.pos")), 0);
  ASSERT_EQ(run(common + segments + " --set gss.segment_threads=1 --out " + shellQuote(dir + "/seg1.pos")), 0);
  ASSERT_EQ(run(common + segments + " --set gss.segment_threads=2 --out " + shellQuote(dir + "/seg2.pos")), 0);
  const std::string seg1 = gss::test::readFile(dir + "/seg1.pos");
  EXPECT_EQ(seg1, gss::test::readFile(dir + "/seg2.pos")) << "the output depends on the number of workers";
  EXPECT_NE(seg1, gss::test::readFile(dir + "/one.pos")) << "no segments were made";
  const Track one = gss::test::readGssPos(dir + "/one.pos"), seg = gss::test::readGssPos(dir + "/seg1.pos");
  ASSERT_GT(one.size(), 800u);
  EXPECT_EQ(seg.size(), one.size());
  const Eval a = evaluateSolution(dir + "/one.pos", dir + "/truth.csv");
  const Eval b = evaluateSolution(dir + "/seg1.pos", dir + "/truth.csv");
  std::printf("urban canyon seed 1: one graph fix %.1f %% wrong %.0f 3-D RMS %.3f m; 3 segments fix %.1f %% wrong %.0f 3-D RMS %.3f m\n",
              a.fixPct, a.wrong, a.rms3d_m, b.fixPct, b.wrong, b.rms3d_m);
  EXPECT_LT(b.rms3d_m, 1.15 * a.rms3d_m);
  EXPECT_EQ(b.wrong, 0.0);
  EXPECT_GT(b.fixPct, a.fixPct - 2.0);
}

TEST(GssMode, DegradedSpirentDriveFloatPeriodsFarBetterThanFbkf) {
  // The Spirent drive made urban-canyon by `gssrtk degrade` (seed 1; the harness's spirent-degraded
  // case). Measured: fbkf 50.8 % / 5 wrong / 4.13 m, gss 53.2 % / 0 / 0.107 m (41.8 % / 1 / 0.45 m
  // before the integer clusters, the filter-fix hypotheses and the adaptive jerk).
  const std::string sp = "sim-spirent-stuttgart-2023/";
  GSS_REQUIRE_DATASET(rover, sp + "Rover-dynamic_MO_Spirent.obs");
  GSS_REQUIRE_DATASET(base, sp + "Base-static_MO_Spirent.obs");
  GSS_REQUIRE_DATASET(gpsNav, sp + "RINEX_GN_Spirent.23N");
  GSS_REQUIRE_DATASET(galNav, sp + "RINEX_EN_Spirent.23L");
  GSS_REQUIRE_DATASET(bxyz, sp + "base.xyz");
  GSS_REQUIRE_DATASET(truth, sp + "truth-dynamic.csv");
  const std::string dir = workDir("spirent");
  const std::string exe = shellQuote(gss::test::gssrtkExe());
  const std::string navs = " --nav " + shellQuote(gpsNav) + " --nav " + shellQuote(galNav);
  ASSERT_EQ(run(exe + " degrade " + shellQuote(rover) + " --truth " + shellQuote(truth) + navs + " --seed 1 --scenario " +
                shellQuote(gss::test::sourceDir() + "/config/scenarios/urban-canyon.ini") + " --quiet --out-dir " + shellQuote(dir)),
            0);
  const std::string common = exe + " solve --rover " + shellQuote(dir + "/Rover-dynamic_MO_Spirent.obs") + " --base " +
                             shellQuote(base) + navs + " --base-pos " + basePosArg(bxyz) +
                             " --systems G,E --elmask 15 --ratio 3 --freqs 2 --armode continuous";
  ASSERT_EQ(run(common + " --mode fbkf --out " + shellQuote(dir + "/fbkf.pos")), 0);
  ASSERT_EQ(run(common + " --mode gss --out " + shellQuote(dir + "/gss.pos")), 0);
  const Eval f = evaluateSolution(dir + "/fbkf.pos", truth);
  const Eval g = evaluateSolution(dir + "/gss.pos", truth);
  std::printf("degraded Spirent seed 1: fbkf fix %.1f %% wrong %.0f 3-D RMS %.3f m; gss fix %.1f %% wrong %.0f 3-D RMS %.3f m\n",
              f.fixPct, f.wrong, f.rms3d_m, g.fixPct, g.wrong, g.rms3d_m);
  EXPECT_LT(g.rms3d_m, 0.4 * f.rms3d_m);  // the bound
  EXPECT_LT(g.wrong, f.wrong);
  EXPECT_GE(g.fixPct, f.fixPct);
}
