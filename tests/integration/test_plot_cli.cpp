// `gssrtk plot` from the command line on the shared kinematic-5km-fujisawa-2021 drive: each figure
// is a PNG of the requested size that decodes (tests/common/png_image.h), is not blank and shows
// the colours of what it plots (one per solution, Q classes, GNSS systems); bad input gives the
// CLI exit code and leaves no file (no figure, no temporary).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "png_image.h"
#include "test_paths.h"

namespace {

namespace fs = std::filesystem;

// Colours the figures use (gss::io::plot): palette entries 0 and 1, Fix, Float, GPS, Galileo.
constexpr std::uint32_t kFirstSeries = 0x1f77b4, kSecondSeries = 0xff7f0e;
constexpr std::uint32_t kFixGreen = 0x00aa00, kFloatOrange = 0xff9600;
constexpr std::uint32_t kGpsBlue = 0x1f77b4, kGalileoGreen = 0x2ca02c;

int run(const std::string& args, std::string* output = nullptr) {
  const std::string cmd = gss::test::gssrtkExe() + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf;
  std::string out;
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) out.append(buf.data(), n);
  const int status = ::pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string q(const std::string& s) { return "'" + s + "'"; }

/** Solutions of the drive, made once: gssrtk forward and fbkf, a copy of forward whose epochs
 *  100-179 are marked float (Q=2) so that the Q colours have two classes, and a copy moved 0.3 m
 *  (so that its error curves do not hide under forward's). */
struct Drive {
  std::string rover, nav, dir, forward, fbkf, mixedQ, shifted;
};

/** Copies a .pos file (rows `week tow x y z Q ...`), marking rows [from, to) float (Q=2) and
 *  moving every position by dx_m along ECEF x. */
void rewritePos(const std::string& in, const std::string& out, int from, int to, double dx_m) {
  std::ifstream f(in);
  std::ofstream o(out);
  int row = 0;
  for (std::string line; std::getline(f, line);) {
    if (line.empty() || line[0] == '%') {
      o << line << "\n";
      continue;
    }
    std::istringstream ss(line);
    std::vector<std::string> fields;
    for (std::string w; ss >> w;) fields.push_back(w);
    if (row >= from && row < to && fields.size() > 5) fields[5] = "2";
    if (fields.size() > 5) fields[2] = std::to_string(std::stod(fields[2]) + dx_m);
    for (std::size_t i = 0; i < fields.size(); ++i) o << (i ? " " : "") << fields[i];
    o << "\n";
    ++row;
  }
}

const Drive& drive() {
  static Drive d = [] {
    Drive x;
    x.rover = gss::test::datasetPath("kinematic-5km-fujisawa-2021/SEPT265G.21O");
    x.nav = gss::test::datasetPath("kinematic-5km-fujisawa-2021/SEPT2650.21P");
    const std::string base = gss::test::datasetPath("kinematic-5km-fujisawa-2021/3034265G.21O");
    if (x.rover.empty() || x.nav.empty() || base.empty()) return x;
    x.dir = (fs::temp_directory_path() / ("gss_plot_cli_" + std::to_string(::getpid()))).string();
    fs::remove_all(x.dir);
    fs::create_directories(x.dir);
    x.forward = x.dir + "/forward.pos";
    x.fbkf = x.dir + "/fbkf.pos";
    x.mixedQ = x.dir + "/mixed-q.pos";
    x.shifted = x.dir + "/shifted.pos";
    const std::string in = " --rover " + q(x.rover) + " --base " + q(base) + " --nav " + q(x.nav) +
                           " --base-pos -3959400.631,3385704.533,3667523.111";
    if (run("solve --mode forward" + in + " --out " + q(x.forward)) != 0 ||
        run("solve --mode fbkf" + in + " --out " + q(x.fbkf)) != 0)
      x.dir.clear();
    else
      rewritePos(x.forward, x.mixedQ, 100, 180, 0.0), rewritePos(x.forward, x.shifted, 0, 0, 0.3);
    return x;
  }();
  return d;
}

#define REQUIRE_DRIVE()                                                                   \
  GSS_REQUIRE_DATASET(roverFile_, "kinematic-5km-fujisawa-2021/SEPT265G.21O");           \
  const Drive& d = drive();                                                               \
  ASSERT_FALSE(d.dir.empty()) << "gssrtk solve failed on kinematic-5km-fujisawa-2021"

/** A fresh folder for the figures of one test. */
std::string outDir(const std::string& name) {
  const fs::path p = fs::path(drive().dir) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

/** The PNG decodes at the given size, is mostly white background and has many colours. */
void expectFigure(const gss::test::PngImage& img, int width, int height) {
  ASSERT_TRUE(img.ok()) << img.error;
  EXPECT_EQ(img.width, width);
  EXPECT_EQ(img.height, height);
  const std::size_t white = img.countNear(0xffffff);
  EXPECT_GT(white, std::size_t(width) * std::size_t(height) / 2);
  EXPECT_LT(white, std::size_t(width) * std::size_t(height) * 99 / 100);  // not blank
  EXPECT_GE(img.distinctColours().size(), 20u);                           // text, grid, lines, anti-aliasing
  EXPECT_GT(img.countNear(0x000000, 40), 2000u);                          // frames, ticks and labels
}

TEST(PlotCli, ErrorsOverlaySolutionsInDistinctColours) {
  REQUIRE_DRIVE();
  const std::string dir = outDir("errors"), out = dir + "/err.png";
  std::string log;
  ASSERT_EQ(run("plot errors --sol " + q(d.forward + ",forward") + " --sol " + q(d.shifted) + " --truth " + q(d.fbkf) +
                    " --size 1000x750 --out " + q(out),
                &log),
            0)
      << log;
  const gss::test::PngImage img = gss::test::readPng(out);
  expectFigure(img, 1000, 750);
  EXPECT_GT(img.countNear(kFirstSeries, 10), 300u);
  EXPECT_GT(img.countNear(kSecondSeries, 10), 300u);
  EXPECT_EQ(filesIn(dir), std::vector<std::string>{"err.png"});  // no temporary left
}

TEST(PlotCli, ErrorsAcceptStaticAndCsvTruth) {
  REQUIRE_DRIVE();
  const std::string dir = outDir("truths");
  // A point truth (the base: errors are the baseline, km-size, still a figure) and a CSV series.
  std::ofstream(dir + "/point.xyz") << "-3959400.631 3385704.533 3667523.111\n";
  {
    std::ofstream csv(dir + "/truth.csv");
    csv << "gps_week,tow_s,x,y,z\n";
    std::ifstream pos(d.fbkf);
    for (std::string line; std::getline(pos, line);) {
      if (line.empty() || line[0] == '%') continue;
      std::istringstream ss(line);
      std::string week, tow, x, y, z;
      ss >> week >> tow >> x >> y >> z;
      csv << week << "," << tow << "," << x << "," << y << "," << z << "\n";
    }
  }
  for (const char* truth : {"point.xyz", "truth.csv"}) {
    const std::string out = dir + "/" + truth + ".png";
    ASSERT_EQ(run("plot errors --sol " + q(d.forward) + " --truth " + q(dir + "/" + truth) + " --out " + q(out)), 0);
    expectFigure(gss::test::readPng(out), 1400, 1000);
  }
}

TEST(PlotCli, TrackIsColouredByQuality) {
  REQUIRE_DRIVE();
  const std::string dir = outDir("track"), out = dir + "/track.png";
  std::string log;
  ASSERT_EQ(run("plot track --sol " + q(d.mixedQ) + " --out " + q(out), &log), 0) << log;
  const gss::test::PngImage img = gss::test::readPng(out);
  ASSERT_TRUE(img.ok()) << img.error;
  expectFigure(img, 1200, img.height);
  EXPECT_GE(img.height, 700);  // 500..1100 px of map plus the title and labels
  EXPECT_GT(img.countNear(kFixGreen, 10), 500u);
  EXPECT_GT(img.countNear(kFloatOrange, 10), 200u);
  ASSERT_EQ(run("plot track --sol " + q(d.fbkf) + " --origin -3959400.631,3385704.533,3667523.111 --size 900x900 --out " +
                q(dir + "/from-base.png")),
            0);
  expectFigure(gss::test::readPng(dir + "/from-base.png"), 900, 900);
}

TEST(PlotCli, TimelineShowsSatellitesRatioAndQ) {
  REQUIRE_DRIVE();
  const std::string dir = outDir("timeline"), out = dir + "/timeline.png";
  ASSERT_EQ(run("plot timeline --sol " + q(d.mixedQ) + " --out " + q(out)), 0);
  const gss::test::PngImage img = gss::test::readPng(out);
  expectFigure(img, 1400, 900);
  EXPECT_GT(img.countNear(kFixGreen), 20000u);     // the Q band
  EXPECT_GT(img.countNear(kFloatOrange), 5000u);
}

TEST(PlotCli, SkyPlotOfTheRover) {
  REQUIRE_DRIVE();
  const std::string dir = outDir("sky"), out = dir + "/sky.png";
  std::string log;
  ASSERT_EQ(run("plot sky --rover " + q(d.rover) + " --nav " + q(d.nav) + " --interval 20 --out " + q(out), &log), 0)
      << log;
  const gss::test::PngImage img = gss::test::readPng(out);
  expectFigure(img, 1000, 1100);
  EXPECT_GT(img.countNear(kGpsBlue, 10), 100u);
  EXPECT_GT(img.countNear(kGalileoGreen, 10), 100u);
}

TEST(PlotCli, BadInputGivesTheExitCodeAndNoFile) {
  REQUIRE_DRIVE();
  const std::string dir = outDir("bad"), out = dir + "/fig.png";
  std::ofstream(dir + "/empty.pos") << "% program   : gssrtk\n%  GPST  x-ecef(m)  y-ecef(m)  z-ecef(m)  Q  ns\n";
  std::ofstream(dir + "/later.csv") << "2300,100.0,-3959400.6,3385704.5,3667523.1\n2300,101.0,-3959400.6,3385704.5,3667523.1\n";
  std::ofstream(dir + "/garbage.pos") << "2176 282600.000 not a number\n";
  const std::vector<std::string> before = filesIn(dir);
  struct Case {
    std::string args;
    int exitCode;
  };
  const std::vector<Case> cases = {
      {"plot errors --sol " + q(dir + "/missing.pos") + " --truth " + q(d.fbkf), 3},
      {"plot errors --sol " + q(dir + "/empty.pos") + " --truth " + q(d.fbkf), 3},
      {"plot errors --sol " + q(d.forward) + " --truth " + q(dir + "/later.csv"), 3},  // no common epoch
      {"plot errors --sol " + q(d.forward) + " --sol " + q(dir + "/garbage.pos") + " --truth " + q(d.fbkf), 3},
      {"plot track --sol " + q(dir + "/empty.pos"), 3},
      {"plot timeline --sol " + q(dir + "/missing.pos"), 3},
      {"plot sky --rover " + q(d.rover) + " --nav " + q(dir + "/missing.nav"), 3},
      {"plot sky --rover " + q(dir + "/missing.obs") + " --nav " + q(d.nav), 3},
      {"plot errors --sol " + q(d.forward), 2},  // no --truth
      {"plot wiggles --sol " + q(d.forward), 2},
      {"plot track --sol " + q(d.forward) + " --sol " + q(d.fbkf), 2},
      {"plot sky --rover " + q(d.rover), 2},
      {"plot track --sol " + q(d.forward) + " --size 10x10", 2},
      {"plot", 2},
  };
  for (const Case& c : cases) {
    std::string log;
    EXPECT_EQ(run(c.args + " --out " + q(out), &log), c.exitCode) << c.args << "\n" << log;
    EXPECT_NE(log.find("gssrtk"), std::string::npos) << c.args;  // a message, not silence
    EXPECT_EQ(filesIn(dir), before) << c.args;
  }
  EXPECT_EQ(run("plot track --sol " + q(d.forward) + " --out " + q(dir + "/fig.jpg")), 2);  // PNG only
  EXPECT_EQ(run("plot track --sol " + q(d.forward) + " --out " + q(dir + "/no/such/folder/fig.png")), 1);
  EXPECT_EQ(filesIn(dir), before);
}

TEST(PlotCli, HelpListsEveryFigure) {
  std::string log;
  ASSERT_EQ(run("plot --help", &log), 0);
  for (const char* word : {"errors", "track", "timeline", "sky", "--truth", "Exit codes"})
    EXPECT_NE(log.find(word), std::string::npos) << word;
}

}  // namespace
