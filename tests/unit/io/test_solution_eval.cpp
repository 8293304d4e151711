// Solution evaluation: .pos and truth readers on hand-made files, interpolation, reference-epoch
// counting and statistics on solutions built from chosen ENU errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "gss/gnss/constants.h"
#include "gss/gnss/error.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/line_reader.h"
#include "gss/io/solution_eval.h"

using namespace gss;

namespace {

std::vector<io::SolutionEpoch> readPosText(const std::string& text) {
  gnss::MemoryLineReader in(text.data(), text.size(), "mem.pos");
  return io::readPos(in);
}

io::TruthTrajectory truthText(const std::string& text, double maxGap_s = io::TruthTrajectory::kDefaultMaxGap_s) {
  gnss::MemoryLineReader in(text.data(), text.size(), "truth.csv");
  return io::TruthTrajectory::fromLines(in, maxGap_s);
}

/** The "file:line: problem" message of a reader error, or "" when nothing was thrown. */
template <typename Fn>
std::string errorOf(Fn&& fn) {
  try {
    fn();
  } catch (const gnss::InputError& e) {
    return e.what();
  }
  return "";
}

std::string tempFile(const std::string& name, const std::string& text) {
  const auto d = std::filesystem::temp_directory_path() / ("gss_solution_eval_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  const std::string p = (d / name).string();
  std::ofstream(p) << text;
  return p;
}

// Spirent base (Stuttgart), a point on the Earth's surface.
const Eigen::Vector3d kTruth_m(4157177.0658, 671230.4766, 4774767.0311);

/** A solution at truth + the given ENU error (the frame at the truth). */
io::SolutionEpoch epochWithError(double tow_s, int q, const Eigen::Vector3d& enu_m) {
  const Eigen::Matrix3d R = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(kTruth_m));
  io::SolutionEpoch e;
  e.time = gnss::GpsTime::fromWeekTow(2244, tow_s);
  e.position_m = kTruth_m + R.transpose() * enu_m;
  e.quality = q;
  return e;
}

}  // namespace

TEST(PosReader, ReadsWeekTowRowsOfOurWriter) {
  const auto s = readPosText(
      "% program   : gssrtk 0.1.0\n"
      "%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)\n"
      "2244  36000.000   4157161.1260    671329.1980   4774767.0310   1  12   0.0052\n"
      "2244  36001.500   4157161.0000    671329.0000   4774767.0000   2   9   0.0100\n");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].time, gnss::GpsTime::fromWeekTow(2244, 36000.0));
  EXPECT_DOUBLE_EQ(s[0].position_m.x(), 4157161.126);
  EXPECT_DOUBLE_EQ(s[0].position_m.z(), 4774767.031);
  EXPECT_EQ(s[0].quality, 1);
  EXPECT_EQ(s[0].numSatellites, 12);
  EXPECT_NEAR(s[1].time - s[0].time, 1.5, 1e-9);
  EXPECT_EQ(s[1].quality, 2);
}

TEST(PosReader, ReadsRnx2rtkpCalendarGpstRows) {
  // Debian rnx2rtkp -e writes the calendar GPST form; 2023/01/08 is the Sunday that starts week 2244.
  const auto s = readPosText(
      "%  GPST                      x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)\n"
      "2023/01/08 10:00:00.000   4156149.0989    673179.9859   4775357.0113   1  12   0.0052\n"
      "2023/01/08 10:09:57.500   4155609.9629    673945.2083   4775718.6230   2   5   0.6562\n");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].time.week(), 2244);
  EXPECT_DOUBLE_EQ(s[0].time.tow_s(), 36000.0);
  EXPECT_NEAR(s[1].time.tow_s(), 36597.5, 1e-9);
  EXPECT_DOUBLE_EQ(s[1].position_m.y(), 673945.2083);
  EXPECT_EQ(s[1].numSatellites, 5);
}

TEST(PosReader, UtcCaptionAppliesLeapSecondsAndLlhColumnsAreConverted) {
  // GPST = UTC + 18 s in 2023; latitude 0, longitude 0, height 0 is (a, 0, 0).
  const auto s = readPosText(
      "%  UTC                   latitude(deg) longitude(deg)  height(m)   Q  ns\n"
      "2023/01/08 09:59:42.000    0.000000000    0.000000000     0.0000   1   8\n"
      "2023/01/08 09:59:43.000   90.000000000    0.000000000   100.0000   5   8\n");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_NEAR(s[0].time.tow_s(), 36000.0, 1e-9);
  EXPECT_NEAR(s[0].position_m.x(), 6378137.0, 1e-6);
  EXPECT_NEAR(s[0].position_m.y(), 0.0, 1e-6);
  // North pole: z = b + h = 6356752.3142 + 100.
  EXPECT_NEAR(s[1].position_m.z(), 6356852.3142, 1e-3);
}

TEST(PosReader, ErrorsNameFileLineAndProblem) {
  const std::string cap = "%  GPST   x-ecef(m)  y-ecef(m)  z-ecef(m)   Q  ns\n";
  const std::string good = "2244 36000.000 4157161.1260 671329.1980 4774767.0310 1 12\n";
  EXPECT_EQ(errorOf([&] { readPosText(cap + good + "2244 36001.000 4157161.1260 67x329.1 4774767.0310 1 12\n"); }),
            "mem.pos:3: bad number '67x329.1'");
  EXPECT_NE(errorOf([&] { readPosText(cap + "2244 36000.000 4157161.1 671329.1 4774767.0\n"); }).find("mem.pos:2: expected"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readPosText(good + "2244 36001.000 4157161.1 671329.1 4774767.0 9 12\n"); }).find("mem.pos:2: bad quality"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readPosText(cap + "2023/13/08 10:00:00.000 4157161.1 671329.1 4774767.0 1 12\n"); }).find("mem.pos:2: bad time"),
            std::string::npos);
  // Latitude/longitude/height read as x/y/z (no caption): not a point near the Earth.
  EXPECT_NE(errorOf([&] { readPosText("2244 36000.000 48.78 9.18 300.0 1 12\n"); }).find("mem.pos:1: position is not"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { readPosText("%  GPST  e-baseline(m) n-baseline(m) u-baseline(m) Q ns\n"); }).find("ENU baseline"),
            std::string::npos);
  const std::string path = tempFile("bad.pos", cap + good + "garbage\n");
  EXPECT_EQ(errorOf([&] { io::readPosFile(path); }).rfind(path + ":3: bad time", 0), 0u);
  EXPECT_EQ(errorOf([&] { io::readPosFile(path + ".missing"); }).rfind(path + ".missing: cannot open", 0), 0u);
}

TEST(TruthReader, StaticPointFromXyzFile) {
  const auto t = truthText("# base\n4157177.06580187 671230.476590636 4774767.03105544\n");
  EXPECT_TRUE(t.isStatic());
  Eigen::Vector3d p;
  ASSERT_TRUE(t.positionAt(gnss::GpsTime::fromWeekTow(2000, 5.0), p));
  EXPECT_DOUBLE_EQ(p.y(), 671230.476590636);
}

TEST(TruthReader, TimeSeriesInterpolatesLinearlyAndRespectsTheGap) {
  const auto t = truthText(
      "# gps_week,tow_s,x,y,z\n"
      "2244,36000.0,4157161.0,671329.0,4774767.0\n"
      "2244,36001.0,4157163.0,671328.0,4774768.0\n"
      "\n"
      "2244,36005.0,4157171.0,671324.0,4774772.0\n");
  EXPECT_FALSE(t.isStatic());
  EXPECT_EQ(t.size(), 3u);
  Eigen::Vector3d p;
  ASSERT_TRUE(t.positionAt(gnss::GpsTime::fromWeekTow(2244, 36000.25), p));
  EXPECT_NEAR(p.x(), 4157161.5, 1e-6);  // 2 m/s in x, 0.25 s
  EXPECT_NEAR(p.y(), 671328.75, 1e-6);
  EXPECT_NEAR(p.z(), 4774767.25, 1e-6);
  // 4 s without truth is more than the default 1.5 s maximum gap: nothing inside, the ends count.
  EXPECT_FALSE(t.positionAt(gnss::GpsTime::fromWeekTow(2244, 36003.0), p));
  ASSERT_TRUE(t.positionAt(gnss::GpsTime::fromWeekTow(2244, 36005.0), p));
  EXPECT_NEAR(p.x(), 4157171.0, 1e-6);
  EXPECT_FALSE(t.positionAt(gnss::GpsTime::fromWeekTow(2244, 35999.9), p));
  EXPECT_FALSE(t.positionAt(gnss::GpsTime::fromWeekTow(2244, 36005.1), p));
  // With a 5 s maximum gap it interpolates: 36003 is halfway between 36001 and 36005.
  const auto loose = truthText("2244,36001.0,4157163.0,671328.0,4774768.0\n2244,36005.0,4157171.0,671324.0,4774772.0\n", 5.0);
  ASSERT_TRUE(loose.positionAt(gnss::GpsTime::fromWeekTow(2244, 36003.0), p));
  EXPECT_NEAR(p.x(), 4157167.0, 1e-6);
  // Grid instants with truth at 1 s: 36000, 36001 (first run) and 36005 (alone) = 3; at 0.5 s: 3 + 1 = 4.
  const auto a = gnss::GpsTime::fromWeekTow(2244, 35990.0), b = gnss::GpsTime::fromWeekTow(2244, 36010.0);
  EXPECT_EQ(t.countGridEpochs(1.0, a, b), 3u);
  EXPECT_EQ(t.countGridEpochs(0.5, a, b), 4u);
  EXPECT_EQ(loose.countGridEpochs(1.0, a, b), 5u);
}

TEST(TruthReader, ErrorsNameFileLineAndProblem) {
  EXPECT_EQ(errorOf([] { truthText("gps_week,tow_s,x,y,z\n2244,36000.0,4157161.0,671329.0\n"); }),
            "truth.csv:2: expected 'x y z' (static) or 'gps_week,tow_s,x,y,z' columns");
  EXPECT_EQ(errorOf([] {
              truthText("2244,36001.0,4157161.0,671329.0,4774767.0\n2244,36001.0,4157161.0,671329.0,4774767.0\n");
            }),
            "truth.csv:2: truth times must strictly increase");
  EXPECT_EQ(errorOf([] { truthText("4157161.0 671329.0 4774767.0\n4157161.0 671329.0 4774767.0\n"); }),
            "truth.csv:2: a static truth has one 'x y z' line");
  EXPECT_NE(errorOf([] { truthText("# nothing\n"); }).find("no truth"), std::string::npos);
  EXPECT_NE(errorOf([] { truthText("48.78 9.18 300\n"); }).find("truth.csv:1: truth is not an ECEF point"),
            std::string::npos);
}

TEST(ErrorStats, NearestRankPercentiles) {
  std::vector<double> m;
  for (int i = 20; i >= 1; --i) m.push_back(i);
  const io::ErrorStats s = io::errorStats(m);
  EXPECT_EQ(s.count, 20u);
  EXPECT_DOUBLE_EQ(s.median_m, 10.0);  // ceil(0.5 * 20) = 10th value
  EXPECT_DOUBLE_EQ(s.p95_m, 19.0);     // ceil(0.95 * 20) = 19th value
  EXPECT_DOUBLE_EQ(s.max_m, 20.0);
  EXPECT_NEAR(s.rms_m, std::sqrt(2870.0 / 20.0), 1e-12);  // sum of i^2, i = 1..20, is 2870
  std::vector<double> none;
  const io::ErrorStats z = io::errorStats(none);
  EXPECT_EQ(z.count, 0u);
  EXPECT_EQ(z.rms_m, 0.0);
}

TEST(SolutionEvaluator, StaticTruthRatesAndClassStatistics) {
  // 10 s at 1 Hz (tow 100..109), solutions at 8 instants, one of them twice:
  //   fixed: 100 (3,4,0 cm), 101 (0,0,-2 cm), 102 (30 cm east: a wrong fix), 105 (0,0,0)
  //   float: 103 (0.3, 0.4, 1.2 m), 104 (0, 1, 0 m)    single: 106 (5, 0, 0 m)
  //   109: float (1, 0, 0 m) and a duplicate fixed row (0, 0, 0.01 m) at the same instant
  const auto truth = io::TruthTrajectory::fromPoint(kTruth_m);
  std::vector<io::SolutionEpoch> sol = {
      epochWithError(100, 1, {0.03, 0.04, 0}), epochWithError(101, 1, {0, 0, -0.02}),
      epochWithError(102, 1, {0.30, 0, 0}),    epochWithError(103, 2, {0.3, 0.4, 1.2}),
      epochWithError(104, 2, {0, 1, 0}),       epochWithError(105, 1, {0, 0, 0}),
      epochWithError(106, 5, {5, 0, 0}),       epochWithError(109, 2, {1, 0, 0}),
      epochWithError(109, 1, {0, 0, 0.01})};
  std::swap(sol[0], sol[5]);  // any order
  io::EvalSettings set;
  set.spanStart = gnss::GpsTime::fromWeekTow(2244, 100);
  set.spanEnd = gnss::GpsTime::fromWeekTow(2244, 109);
  const io::SolutionEvaluator ev(truth, set);
  std::vector<io::EpochError> per;
  const io::SolutionStats st = ev.evaluate(sol, &per);
  EXPECT_DOUBLE_EQ(st.interval_s, 1.0);
  EXPECT_EQ(st.referenceEpochs, 10u);
  EXPECT_EQ(st.solutionEpochs, 9u);
  EXPECT_EQ(st.evaluatedEpochs, 9u);
  EXPECT_EQ(st.epochsWithSolution, 8u);  // 107, 108 missing; 109 twice
  EXPECT_EQ(st.fixedEpochs, 5u);         // 100, 101, 102, 105, 109
  EXPECT_DOUBLE_EQ(st.fixRate(), 0.5);
  EXPECT_DOUBLE_EQ(st.availability(), 0.8);
  EXPECT_EQ(st.wrongFixes, 1u);
  ASSERT_EQ(per.size(), 9u);
  EXPECT_NEAR(per.front().enu_m.x(), 0.03, 1e-6);  // sorted by time: tow 100 first
  EXPECT_NEAR(per.front().enu_m.y(), 0.04, 1e-6);

  // Fixed rows: H = 0.05, 0, 0.30, 0, 0; V = 0, 0.02, 0, 0, 0.01.
  EXPECT_EQ(st.fixed.epochs, 5u);
  EXPECT_NEAR(st.fixed.horizontal.rms_m, std::sqrt((0.0025 + 0.09) / 5), 1e-6);
  EXPECT_NEAR(st.fixed.horizontal.median_m, 0.0, 1e-6);
  EXPECT_NEAR(st.fixed.horizontal.max_m, 0.30, 1e-6);
  EXPECT_NEAR(st.fixed.vertical.rms_m, std::sqrt((0.0004 + 0.0001) / 5), 1e-6);
  EXPECT_NEAR(st.fixed.vertical.p95_m, 0.02, 1e-6);
  // Float rows: H = 0.5, 1, 1; V = 1.2, 0, 0; 3-D = 1.3, 1, 1.
  EXPECT_EQ(st.floating.epochs, 3u);
  EXPECT_NEAR(st.floating.horizontal.rms_m, std::sqrt((0.25 + 1 + 1) / 3), 1e-6);
  EXPECT_NEAR(st.floating.vertical.rms_m, std::sqrt(1.44 / 3), 1e-6);
  EXPECT_NEAR(st.floating.spatial.max_m, 1.3, 1e-6);
  EXPECT_NEAR(st.floating.spatial.median_m, 1.0, 1e-6);
  // All rows include the single solution: H max 5 m, 9 rows.
  EXPECT_EQ(st.all.epochs, 9u);
  EXPECT_NEAR(st.all.horizontal.max_m, 5.0, 1e-6);
  EXPECT_NEAR(st.all.horizontal.rms_m, std::sqrt((0.0025 + 0.09 + 0.25 + 1 + 25 + 1) / 9), 1e-6);
}

TEST(SolutionEvaluator, TimeSeriesTruthLimitsTheReferenceSpan) {
  // Truth 100..104 at 0.5 s; solutions 1 Hz from 98 to 106: only 100..104 are evaluated.
  std::string csv = "# gps_week,tow_s,x,y,z\n";
  for (int i = 0; i <= 8; ++i) {
    char line[128];
    std::snprintf(line, sizeof line, "2244,%.1f,%.4f,%.4f,%.4f\n", 100 + 0.5 * i, kTruth_m.x(), kTruth_m.y(),
                  kTruth_m.z());
    csv += line;
  }
  const auto truth = truthText(csv);
  std::vector<io::SolutionEpoch> sol;
  for (int t = 98; t <= 106; ++t) sol.push_back(epochWithError(t, t % 2 ? 2 : 1, {0, 0, 0.0001 * t}));
  const io::SolutionStats st = io::SolutionEvaluator(truth).evaluate(sol);
  EXPECT_DOUBLE_EQ(st.interval_s, 1.0);  // the solution's step, not the truth's
  EXPECT_EQ(st.referenceEpochs, 5u);
  EXPECT_EQ(st.evaluatedEpochs, 5u);
  EXPECT_EQ(st.fixedEpochs, 3u);  // 100, 102, 104
  EXPECT_DOUBLE_EQ(st.fixRate(), 0.6);
  EXPECT_DOUBLE_EQ(st.availability(), 1.0);
  EXPECT_NEAR(st.all.vertical.max_m, 0.0104, 1e-6);
  EXPECT_EQ(st.wrongFixes, 0u);
}

TEST(SolutionEvaluator, EmptySolutionGivesZerosNotNan) {
  const auto truth = truthText("2244,100.0,4157161.0,671329.0,4774767.0\n2244,101.0,4157161.0,671329.0,4774767.0\n");
  const io::SolutionStats st = io::SolutionEvaluator(truth).evaluate({});
  EXPECT_EQ(st.referenceEpochs, 2u);
  EXPECT_EQ(st.fixRate(), 0.0);
  EXPECT_EQ(st.all.horizontal.rms_m, 0.0);
  EXPECT_EQ(io::formatOrDash(st.all.horizontal.rms_m, 3, st.all.epochs > 0), "-");
  EXPECT_EQ(io::formatOrDash(std::nan(""), 3), "-");
  EXPECT_EQ(io::formatOrDash(0.0125, 3), "0.013");
  const io::SolutionStats none = io::SolutionEvaluator(io::TruthTrajectory::fromPoint(kTruth_m)).evaluate({});
  EXPECT_EQ(none.referenceEpochs, 0u);
  EXPECT_EQ(none.availability(), 0.0);
}
