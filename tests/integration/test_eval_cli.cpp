// `gssrtk eval` and `gssrtk degrade` from the command line. eval: hand-computed statistics of a
// small solution against a truth point on the equator at longitude 0 (there east = +y, north = +z,
// up = +x, so ENU offsets are plain ECEF offsets), the same against a time-series truth and a .pos
// truth, the per-epoch CSV, --max-gap, exit codes. degrade: faults.json agrees with faults.csv, is
// deterministic and the subcommand equals `simulate --degrade`.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "test_paths.h"
#include "test_process.h"

namespace {

using gss::test::jsonNumber;

namespace fs = std::filesystem;

using Result = gss::test::CommandResult;

/** The CLI with `args`; stdout only (the tables and JSON), stderr discarded. */
Result run(const std::string& args) {
  return gss::test::runCommand(gss::test::gssrtkExe() + " " + args, gss::test::Capture::StdoutOnly);
}

std::string readAll(const std::string& path) { return gss::test::readFile(path); }

using gss::test::writeFile;

fs::path workDir(const std::string& name) { return gss::test::freshDir("gss_eval_cli", name); }

/** The number after the keys `path` found one after the other in a JSON text (NaN if missing). */

constexpr double kA_m = 6378137.0;  // truth on the equator at lon 0, height 0
constexpr int kWeek = 2300;
constexpr double kTow0_s = 1000.0;

/** A .pos row of our format: position = truth + (up, east, north) = ECEF (x, y, z) offsets. */
std::string posRow(double tow_s, double e, double n, double u, int q) {
  char b[200];
  std::snprintf(b, sizeof b, "%d %.3f %.4f %.4f %.4f %d 10\n", kWeek, tow_s, kA_m + u, e, n, q);
  return b;
}

/** Epochs 0..4 at 1 s, epoch 3 missing: the hand-computed case of the tests below. */
std::string samplePos() {
  return "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns\n" +
         posRow(kTow0_s + 0, 0.03, 0.04, 0.00, 1) +   // H 0.05, V 0
         posRow(kTow0_s + 1, 0.00, 0.00, 0.02, 1) +   // H 0,    V 0.02
         posRow(kTow0_s + 2, 0.30, 0.40, -0.12, 2) +  // H 0.5,  V 0.12 (float)
         posRow(kTow0_s + 4, 0.12, 0.00, 0.00, 1);    // H 0.12: a wrong fix (> 0.10 m)
}

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = workDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    sol_ = (dir_ / "sol.pos").string();
    point_ = (dir_ / "truth.xyz").string();
    writeFile(sol_, samplePos());
    writeFile(point_, "6378137.0 0 0\n");
  }
  fs::path dir_;
  std::string sol_, point_;
};

void expectSampleStats(const std::string& json) {
  EXPECT_EQ(jsonNumber(json, {"reference_epochs"}), 5);
  EXPECT_EQ(jsonNumber(json, {"epochs_with_solution"}), 4);
  EXPECT_NEAR(jsonNumber(json, {"fix_rate_pct"}), 60.0, 1e-9);
  EXPECT_NEAR(jsonNumber(json, {"availability_pct"}), 80.0, 1e-9);
  EXPECT_EQ(jsonNumber(json, {"wrong_fixes"}), 1);
  // all: H = {0.05, 0, 0.5, 0.12}: RMS sqrt(0.266925 / 4), nearest-rank median index 1, 95th index 3
  EXPECT_NEAR(jsonNumber(json, {"all", "horizontal", "rms_m"}), std::sqrt(0.266925 / 4), 1e-4);
  EXPECT_NEAR(jsonNumber(json, {"all", "horizontal", "median_m"}), 0.05, 1e-4);
  EXPECT_NEAR(jsonNumber(json, {"all", "horizontal", "p95_m"}), 0.5, 1e-4);
  EXPECT_NEAR(jsonNumber(json, {"all", "vertical", "max_m"}), 0.12, 1e-4);
  // fixed: H = {0.05, 0, 0.12}, V = {0, 0.02, 0}
  EXPECT_EQ(jsonNumber(json, {"fixed", "epochs"}), 3);
  EXPECT_NEAR(jsonNumber(json, {"fixed", "horizontal", "rms_m"}), std::sqrt((0.0025 + 0.0144) / 3), 1e-4);
  EXPECT_NEAR(jsonNumber(json, {"fixed", "vertical", "rms_m"}), std::sqrt(0.0004 / 3), 1e-4);
  // float: the one Q=2 epoch
  EXPECT_EQ(jsonNumber(json, {"float", "epochs"}), 1);
  EXPECT_NEAR(jsonNumber(json, {"float", "horizontal", "rms_m"}), 0.5, 1e-4);
  EXPECT_NEAR(jsonNumber(json, {"float", "vertical", "rms_m"}), 0.12, 1e-4);
  EXPECT_NEAR(jsonNumber(json, {"float", "spatial", "max_m"}), std::sqrt(0.25 + 0.0144), 1e-4);
}

}  // namespace

TEST_F(EvalCli, JsonStatisticsAgainstStaticPointAreTheHandComputedOnes) {
  const Result r = run("eval --sol " + sol_ + " --truth " + point_ + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("\"truth_kind\": \"static\""), std::string::npos) << r.output;
  expectSampleStats(r.output);
}

TEST_F(EvalCli, TimeSeriesTruthGivesTheSameStatistics) {
  // the same static point as a 0.5 s time series over the solution's span (which it defines)
  std::string csv = "gps_week,tow_s,x,y,z\n";
  for (int k = 0; k <= 8; ++k) csv += std::to_string(kWeek) + "," + std::to_string(kTow0_s + 0.5 * k) + ",6378137.0,0,0\n";
  const std::string truth = (dir_ / "truth.csv").string();
  writeFile(truth, csv);
  const Result r = run("eval --sol " + sol_ + " --truth " + truth + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("\"truth_kind\": \"series\""), std::string::npos);
  expectSampleStats(r.output);
}

TEST_F(EvalCli, MaxGapDecidesWhetherTruthIsBridged) {
  // truth samples at 0, 1, 4 s: the 3 s gap holds epoch 2 (and the missing epoch 3)
  std::string csv;
  for (const double t : {0.0, 1.0, 4.0}) csv += std::to_string(kWeek) + "," + std::to_string(kTow0_s + t) + ",6378137.0,0,0\n";
  const std::string truth = (dir_ / "gappy.csv").string();
  writeFile(truth, csv);
  const Result strict = run("eval --sol " + sol_ + " --truth " + truth + " --json");
  ASSERT_EQ(strict.exitCode, 0);
  EXPECT_EQ(jsonNumber(strict.output, {"reference_epochs"}), 3);  // 0, 1, 4
  EXPECT_EQ(jsonNumber(strict.output, {"float", "epochs"}), 0);
  const Result bridged = run("eval --sol " + sol_ + " --truth " + truth + " --max-gap 3.5 --json");
  ASSERT_EQ(bridged.exitCode, 0);
  expectSampleStats(bridged.output);
}

TEST_F(EvalCli, PerEpochCsvHoldsTheEnuErrors) {
  const std::string csv = (dir_ / "errors.csv").string();
  ASSERT_EQ(run("eval --sol " + sol_ + " --truth " + point_ + " --per-epoch " + csv).exitCode, 0);
  std::istringstream in(readAll(csv));
  std::string line;
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0], "gps_week,tow_s,q,east_m,north_m,up_m,horizontal_m,vertical_m");
  EXPECT_EQ(rows[3], "2300,1002.000,2,0.3000,0.4000,-0.1200,0.5000,0.1200");
  EXPECT_EQ(rows[4], "2300,1004.000,1,0.1200,0.0000,0.0000,0.1200,0.0000");
}

TEST_F(EvalCli, TableIsHumanReadable) {
  const Result r = run("eval --sol " + sol_ + " --truth " + point_);
  ASSERT_EQ(r.exitCode, 0);
  EXPECT_NE(r.output.find("availability 80.0 %"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fix rate 60.0 %"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrong fixes 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| float | 1 | 0.500 |"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("nan"), std::string::npos);
}

TEST_F(EvalCli, PosTruthUsesItsFixedEpochs) {
  // truth = a reference .pos: its fixed epochs at the true point, a float epoch far off (ignored)
  const std::string ref = (dir_ / "ref.pos").string();
  std::string text;
  for (int k = 0; k <= 4; ++k) text += posRow(kTow0_s + k, 0, 0, 0, 1);
  text += posRow(kTow0_s + 4.5, 5.0, 5.0, 5.0, 2);
  writeFile(ref, text);
  const Result r = run("eval --sol " + sol_ + " --truth " + ref + " --json");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("\"truth_kind\": \"pos\""), std::string::npos);
  expectSampleStats(r.output);
}

TEST_F(EvalCli, ExitCodes) {
  EXPECT_EQ(run("eval --help").exitCode, 0);
  EXPECT_EQ(run("eval --sol " + sol_).exitCode, 2);                                  // no --truth
  EXPECT_EQ(run("eval --sol " + sol_ + " --truth " + point_ + " --bogus").exitCode, 2);
  EXPECT_EQ(run("eval --sol " + sol_ + " --truth " + point_ + " --max-gap -1").exitCode, 2);
  EXPECT_EQ(run("eval --sol " + (dir_ / "missing.pos").string() + " --truth " + point_).exitCode, 3);
  const std::string bad = (dir_ / "bad.pos").string();
  writeFile(bad, posRow(kTow0_s, 0, 0, 0, 1) + "2300 1001.000 not-a-number 0 0 1 10\n");
  EXPECT_EQ(run("eval --sol " + bad + " --truth " + point_).exitCode, 3);
  // a time series that does not overlap the solution: nothing to evaluate
  const std::string far = (dir_ / "far.csv").string();
  writeFile(far, "2300,5000.0,6378137.0,0,0\n2300,5001.0,6378137.0,0,0\n");
  const Result r = run("eval --sol " + sol_ + " --truth " + far + " --json");
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_EQ(jsonNumber(r.output, {"evaluated_epochs"}), 0);
  EXPECT_EQ(r.output.find("nan"), std::string::npos);
}

namespace {

/** Occurrences of each fault kind (6th field) in faults.csv. */
std::map<std::string, int> kindsInCsv(const std::string& path) {
  std::map<std::string, int> kinds;
  std::istringstream in(readAll(path));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("gps_week", 0) == 0) continue;
    std::vector<std::string> f(1);
    for (const char c : line) {
      if (c == ',') f.emplace_back();
      else f.back().push_back(c);
    }
    if (f.size() == 8) ++kinds[f[5]];
  }
  return kinds;
}

}  // namespace

TEST(DegradeCli, ManifestMatchesFaultsCsvAndIsDeterministic) {
  GSS_REQUIRE_DATASET(rover, "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs");
  GSS_REQUIRE_DATASET(truth, "sim-spirent-stuttgart-2023/truth-dynamic.csv");
  GSS_REQUIRE_DATASET(gps, "sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N");
  GSS_REQUIRE_DATASET(gal, "sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L");
  const std::string scenario = gss::test::sourceDir() + "/config/scenarios/urban-canyon.ini";
  const std::string common = " --truth " + truth + " --nav " + gps + " " + gal + " --scenario " + scenario + " --seed 5 --quiet";
  const fs::path a = workDir("degrade_a"), b = workDir("degrade_b");
  ASSERT_EQ(run("degrade " + rover + common + " --out-dir " + a.string()).exitCode, 0);
  const std::string json = readAll((a / "faults.json").string());
  const std::string obs = readAll((a / "Rover-dynamic_MO_Spirent.obs").string());
  ASSERT_FALSE(json.empty());

  // counts per kind = lines per kind in faults.csv; the fault list has one object per line
  const std::map<std::string, int> kinds = kindsInCsv((a / "faults.csv").string());
  ASSERT_GT(kinds.count("slip"), 0u);
  int total = 0;
  for (const auto& [kind, n] : kinds) {
    EXPECT_EQ(jsonNumber(json, {"counts", kind}), n) << kind;
    total += n;
  }
  std::size_t objects = 0;
  for (std::size_t at = json.find("\"kind\":"); at != std::string::npos; at = json.find("\"kind\":", at + 1)) ++objects;
  EXPECT_EQ(objects, std::size_t(total));
  EXPECT_EQ(jsonNumber(json, {"seed"}), 5);
  EXPECT_EQ(jsonNumber(json, {"stats", "epochs_in"}), 601);
  EXPECT_NE(json.find("\"canyon.fraction\": "), std::string::npos);  // settings read are recorded

  // same inputs, same bytes (paths aside); `simulate --degrade` is the same degrader
  ASSERT_EQ(run("simulate --degrade " + rover + common + " --out-dir " + b.string()).exitCode, 0);
  std::string jsonB = readAll((b / "faults.json").string());
  for (std::size_t at; (at = jsonB.find(b.string())) != std::string::npos;) jsonB.replace(at, b.string().size(), a.string());
  EXPECT_EQ(jsonB, json);
  EXPECT_EQ(readAll((b / "Rover-dynamic_MO_Spirent.obs").string()), obs);
  EXPECT_EQ(readAll((b / "faults.csv").string()), readAll((a / "faults.csv").string()));
}

TEST(DegradeCli, UsageErrors) {
  EXPECT_EQ(run("degrade --help").exitCode, 0);
  EXPECT_NE(run("degrade --help").output.find("faults.json"), std::string::npos);
  EXPECT_EQ(run("degrade --out-dir /tmp/x --truth t.csv --nav n.rnx").exitCode, 2);           // no rover
  EXPECT_EQ(run("degrade r.obs --out-dir /tmp/x --truth t.csv --nav n.rnx --duration 5").exitCode, 2);
  EXPECT_EQ(run("degrade r.obs --out-dir /tmp/x --nav n.rnx").exitCode, 2);                    // no truth
}
