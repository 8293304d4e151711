// `gssrtk solve --sat-status FILE` with the RTK filter modes and gss (doc/formats.md, "Satellite
// status, RTK"): the file is there with its header, its values are plausible (elevations 0-90 deg, fixed
// epochs' phase DD residuals below 2 cm, one reference line per DD group, both passes of fbkf), it
// does not change the .pos, and a run that fails leaves no file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "test_paths.h"
#include "test_process.h"

namespace fs = std::filesystem;

namespace {

constexpr char kHeader[] =
    "# week,tow_s,sat,used,az_deg,el_deg,pass,q,frq,band,ref,phase_res_m,phase_sigma_m,phase_used,code_res_m,"
    "code_sigma_m,code_used,arc,lock,slip,lli";

struct Line {
  int week = 0, used = 0, q = 0, frq = 0, phaseUsed = 0, codeUsed = 0;
  double tow = 0, az = 0, el = 0, phaseRes = 0, phaseSigma = 0, codeRes = 0, codeSigma = 0;
  std::string sat, ref, pass;
  long arc = 0, lock = 0;
};

/** The data lines; a malformed line fails the test (ADD_FAILURE) and is skipped. */
std::vector<Line> readStatus(const std::string& path, std::string& header) {
  std::ifstream in(path);
  std::getline(in, header);
  std::vector<Line> lines;
  for (std::string s; std::getline(in, s);) {
    Line l;
    char sat[4] = {}, ref[4] = {}, pass = 0, band = 0;
    int slip = 0, lli = 0, end = 0;
    const int n = std::sscanf(s.c_str(), "%d,%lf,%3[^,],%d,%lf,%lf,%c,%d,%d,%c,%3[^,],%lf,%lf,%d,%lf,%lf,%d,%ld,%ld,%d,%d%n",
                              &l.week, &l.tow, sat, &l.used, &l.az, &l.el, &pass, &l.q, &l.frq, &band, ref, &l.phaseRes,
                              &l.phaseSigma, &l.phaseUsed, &l.codeRes, &l.codeSigma, &l.codeUsed, &l.arc, &l.lock, &slip,
                              &lli, &end);
    if (n != 21 || std::size_t(end) != s.size()) {
      ADD_FAILURE() << "not 21 columns: " << s;
      continue;
    }
    l.sat = sat;
    l.ref = ref;
    l.pass = std::string(1, pass);
    lines.push_back(l);
  }
  return lines;
}

std::string workDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gss_satstat_it_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d.string();
}

struct Nagoya {
  std::string rover, base, nav, basePos;
  std::string command(const std::string& mode, const std::string& out) const {
    return gss::test::shellQuote(gss::test::gssrtkExe()) + " solve -q --mode " + mode + " --rover " +
           gss::test::shellQuote(rover) + " --base " + gss::test::shellQuote(base) + " --nav " +
           gss::test::shellQuote(nav) + " --base-pos " + basePos + " --out " + gss::test::shellQuote(out);
  }
};

/** Lines come in processing order (backward: time decreasing): along each arc of each pass the
 *  lock count starts at 0 and grows. */
void expectLockGrowsAlongEachArc(const std::vector<Line>& lines) {
  std::map<std::pair<std::string, long>, long> lastLock;  // (pass, arc) -> lock at its previous line
  for (const Line& l : lines) {
    if (l.arc == 0) continue;
    const auto it = lastLock.find({l.pass, l.arc});
    if (it != lastLock.end()) {
      EXPECT_GT(l.lock, it->second) << l.pass << " arc " << l.arc;
    } else {
      EXPECT_EQ(l.lock, 0) << l.pass << " arc " << l.arc << " starts at lock 0";
    }
    lastLock[{l.pass, l.arc}] = l.lock;
  }
}

#define GSS_NAGOYA(var)                                                       \
  GSS_REQUIRE_DATASET(var##Rover, "static-1m-nagoya-2024/rover.obs");        \
  GSS_REQUIRE_DATASET(var##Base, "static-1m-nagoya-2024/base.obs");          \
  GSS_REQUIRE_DATASET(var##Nav, "static-1m-nagoya-2024/base.nav");           \
  GSS_REQUIRE_DATASET(var##Xyz, "static-1m-nagoya-2024/base.xyz");           \
  const Nagoya var{var##Rover, var##Base, var##Nav, gss::test::basePosArg(var##Xyz)}

/** `mode` on Nagoya with --sat-status into `dir`/s.sat.csv and once without it: both exit 0, the
 *  status file is published (no temporary left) and a side output (the same .pos); `lines` the
 *  status lines, their header checked. */
void statusRun(const Nagoya& ds, const std::string& mode, const std::string& dir, std::vector<Line>& lines) {
  const std::string pos = dir + "/s.pos", plain = dir + "/plain.pos", sat = dir + "/s.sat.csv";
  const gss::test::CommandResult r = gss::test::runCommand(ds.command(mode, pos) + " --sat-status " + gss::test::shellQuote(sat));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  ASSERT_TRUE(fs::exists(sat));
  EXPECT_FALSE(fs::exists(sat + ".tmp~"));
  ASSERT_EQ(gss::test::runCommand(ds.command(mode, plain)).exitCode, 0);
  EXPECT_EQ(gss::test::readFile(pos), gss::test::readFile(plain));
  std::string header;
  lines = readStatus(sat, header);
  EXPECT_EQ(header, kHeader);
}

using GraphGroup = std::tuple<double, char, int>;  // tow, system, frq: a graph's DD group

/** The graph's lines: per group the phase residuals (each SD less the group's weighted common mode)
 *  sum to 0 with weights 1 / sigma^2, to the file's 4 decimals (each residual within 0.05 mm, each
 *  weight within ~2 %: sigma +- 0.05 mm). */
void expectGroupResidualsSumToZero(const std::vector<Line>& lines) {
  std::map<GraphGroup, double> weightedSum, weightedScale;
  for (const Line& l : lines) {
    if (l.phaseUsed != 1) continue;
    const GraphGroup g{l.tow, l.sat[0], l.frq};
    weightedSum[g] += l.phaseRes / (l.phaseSigma * l.phaseSigma);
    weightedScale[g] += (0.6e-4 + 0.02 * std::abs(l.phaseRes)) / (l.phaseSigma * l.phaseSigma);
  }
  ASSERT_FALSE(weightedSum.empty());
  for (const auto& [g, sum] : weightedSum) EXPECT_LT(std::abs(sum), weightedScale[g]) << std::get<0>(g) << " " << std::get<1>(g);
}

}  // namespace

TEST(RtkSatStatusCli, FbkfWritesBothPassesWithPlausibleValues) {
  GSS_NAGOYA(ds);
  // The status file is a side output: the solutions are those of a run without it (statusRun).
  std::vector<Line> lines;
  statusRun(ds, "fbkf", workDir("fbkf"), lines);
  ASSERT_GT(lines.size(), 1000u);
  std::map<std::string, std::size_t> perPass;
  std::size_t fixedPhase = 0, refLines = 0;
  double worstFixed_m = 0;
  // Per (pass, tow, system, frq): the references named by the DD lines and the lines that are references.
  using Group = std::tuple<std::string, double, char, int>;
  std::map<Group, std::set<std::string>> named, refs;
  for (const Line& l : lines) {
    ++perPass[l.pass];
    EXPECT_EQ(l.week, 2320);
    EXPECT_GE(l.el, 0.0) << l.sat;
    EXPECT_LE(l.el, 90.0) << l.sat;
    EXPECT_GE(l.az, 0.0) << l.sat;
    EXPECT_LT(l.az, 360.0) << l.sat;
    EXPECT_TRUE(l.frq == 1 || l.frq == 2) << l.frq;  // the default 2 frequencies
    EXPECT_TRUE(l.used >= -1 && l.used <= 1);
    const Group g{l.pass, l.tow, l.sat[0], l.frq};
    if (l.ref == l.sat) {
      ++refLines;
      refs[g].insert(l.sat);
      EXPECT_EQ(l.phaseRes, 0.0);  // a reference has no DD of its own
      EXPECT_EQ(l.codeRes, 0.0);
      continue;
    }
    if (l.phaseUsed != 0 || l.codeUsed != 0) {
      ASSERT_NE(l.ref, "-");
      named[g].insert(l.ref);
    }
    if (l.phaseUsed == 1) {
      EXPECT_GT(l.phaseSigma, 0.001);
      EXPECT_LT(l.phaseSigma, 0.1);
      EXPECT_GT(l.arc, 0);
    }
    if (l.codeUsed == 1) {
      EXPECT_GT(l.codeSigma, l.phaseSigma);
    }
    if (l.q == 1 && l.phaseUsed == 1) {
      ++fixedPhase;
      worstFixed_m = std::max(worstFixed_m, std::abs(l.phaseRes));
    }
  }
  // fbkf: both passes, the same epochs and satellites in each.
  EXPECT_EQ(perPass.size(), 2u);
  EXPECT_GT(perPass["F"], 0u);
  EXPECT_EQ(perPass["F"], perPass["B"]);
  expectLockGrowsAlongEachArc(lines);
  // Nagoya fixes every epoch (doc/benchmarks.md); its fixed phase residuals are mm-level.
  EXPECT_GT(fixedPhase, lines.size() / 2);
  EXPECT_LT(worstFixed_m, 0.02);
  // Every DD names the reference of its group, and that reference has its own line marked so.
  EXPECT_GT(refLines, 0u);
  for (const auto& [g, names] : named) {
    EXPECT_EQ(names.size(), 1u) << std::get<0>(g) << " " << std::get<1>(g) << " " << std::get<2>(g);
    EXPECT_EQ(refs[g], names) << std::get<0>(g) << " " << std::get<1>(g) << " " << std::get<2>(g);
  }
}

TEST(RtkSatStatusCli, ForwardWritesOnePassInTimeOrderWithGrowingLock) {
  GSS_NAGOYA(ds);
  const std::string dir = workDir("forward"), pos = dir + "/f.pos", sat = dir + "/f.sat.csv";
  const gss::test::CommandResult r = gss::test::runCommand(ds.command("forward", pos) + " --sat-status " + gss::test::shellQuote(sat));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::string header;
  const std::vector<Line> lines = readStatus(sat, header);
  ASSERT_FALSE(lines.empty());
  double lastTow = -1;
  for (const Line& l : lines) {
    EXPECT_EQ(l.pass, "F");
    EXPECT_GE(l.tow, lastTow);
    lastTow = l.tow;
  }
  expectLockGrowsAlongEachArc(lines);
}

TEST(RtkSatStatusCli, GssWritesTheGraphsResidualsPerPosition) {
  // --mode gss: one line per satellite and slot of every solved position (pass G), in time order;
  // the residuals are each group's SDs less their weighted common mode, so per group
  // sum res / sigma^2 = 0, and every member names the group's reference, itself a member.
  GSS_NAGOYA(ds);
  std::vector<Line> lines;
  statusRun(ds, "gss", workDir("gss"), lines);
  ASSERT_GT(lines.size(), 1000u);
  expectGroupResidualsSumToZero(lines);
  std::map<GraphGroup, std::set<std::string>> refs, members;
  double lastTow = -1, worstFixed_m = 0;
  std::size_t fixedPhase = 0;
  for (const Line& l : lines) {
    EXPECT_EQ(l.pass, "G");
    EXPECT_GE(l.tow, lastTow);
    lastTow = l.tow;
    if (l.phaseUsed != 1) continue;
    EXPECT_GT(l.phaseSigma, 0.001);
    EXPECT_GT(l.arc, 0);
    const GraphGroup g{l.tow, l.sat[0], l.frq};
    refs[g].insert(l.ref);
    members[g].insert(l.sat);
    if (l.q == 1) {
      ++fixedPhase;
      worstFixed_m = std::max(worstFixed_m, std::abs(l.phaseRes));
    }
  }
  EXPECT_GT(fixedPhase, lines.size() / 2);
  EXPECT_LT(worstFixed_m, 0.02);
  ASSERT_FALSE(refs.empty());
  for (const auto& [g, names] : refs) {
    ASSERT_EQ(names.size(), 1u);
    EXPECT_EQ(members[g].count(*names.begin()), 1u);
  }
}

TEST(RtkSatStatusCli, GssWindowWritesEachPositionFromTheWindowThatOutputsIt) {
  // --mode gss-window: the same columns, pass G, one line per satellite and slot of every output
  // position in time order (written as it leaves the window); the .pos unchanged by it. Nagoya is
  // fixed throughout: the same lines (epoch, satellite, slot, reference, use) as the global graph's,
  // and per group the residuals less the common mode sum to 0 with weights 1 / sigma^2.
  GSS_NAGOYA(ds);
  std::vector<Line> lines, global;
  statusRun(ds, "gss-window", workDir("gss-window"), lines);
  statusRun(ds, "gss", workDir("gss-window-global"), global);
  ASSERT_GT(lines.size(), 1000u);
  ASSERT_EQ(lines.size(), global.size());
  expectGroupResidualsSumToZero(lines);
  double lastTow = -1;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const Line &l = lines[k], &g = global[k];
    EXPECT_EQ(l.pass, "G");
    EXPECT_GE(l.tow, lastTow);
    lastTow = l.tow;
    EXPECT_EQ(std::tie(l.tow, l.sat, l.frq, l.ref, l.phaseUsed, l.codeUsed, l.arc, l.lock),
              std::tie(g.tow, g.sat, g.frq, g.ref, g.phaseUsed, g.codeUsed, g.arc, g.lock))
        << l.tow << " " << l.sat;
    if (l.phaseUsed == 1 && l.q == 1) {
      EXPECT_LT(std::abs(l.phaseRes), 0.02);
    }
  }
}

TEST(RtkSatStatusCli, FailedRunsLeaveNoStatusFile) {
  GSS_NAGOYA(ds);
  GSS_REQUIRE_DATASET(oldNav, "static-3km-geonet-2005/07590920.05n");
  const std::string dir = workDir("failed"), sat = dir + "/s.sat.csv";
  // The .pos cannot be created: the passes have already streamed their lines when it fails.
  const gss::test::CommandResult badOut =
      gss::test::runCommand(ds.command("fbkf", dir + "/no/such/dir/x.pos") + " --sat-status " + gss::test::shellQuote(sat));
  EXPECT_EQ(badOut.exitCode, 3) << badOut.output;
  EXPECT_FALSE(fs::exists(sat));
  EXPECT_FALSE(fs::exists(sat + ".tmp~"));
  // No solution at all (2005 ephemerides for a 2024 recording): exit 4, no file.
  Nagoya noEph = ds;
  noEph.nav = oldNav;
  const gss::test::CommandResult none =
      gss::test::runCommand(noEph.command("forward", dir + "/y.pos") + " --sat-status " + gss::test::shellQuote(sat));
  EXPECT_EQ(none.exitCode, 4) << none.output;
  EXPECT_FALSE(fs::exists(sat));
  EXPECT_FALSE(fs::exists(sat + ".tmp~"));
  // A status file that cannot be created is an input error naming it.
  const std::string badSat = dir + "/no/such/dir/s.csv";
  const gss::test::CommandResult badPath =
      gss::test::runCommand(ds.command("forward", dir + "/z.pos") + " --sat-status " + gss::test::shellQuote(badSat));
  EXPECT_EQ(badPath.exitCode, 3) << badPath.output;
  EXPECT_NE(badPath.output.find(badSat), std::string::npos) << badPath.output;
  EXPECT_FALSE(fs::exists(dir + "/z.pos"));
  // gss-window streams its lines as positions leave the window: still nothing without a solution,
  // nor when the status path is bad (and then no .pos either).
  const gss::test::CommandResult windowNone =
      gss::test::runCommand(noEph.command("gss-window", dir + "/w.pos") + " --sat-status " + gss::test::shellQuote(sat));
  EXPECT_EQ(windowNone.exitCode, 4) << windowNone.output;
  EXPECT_FALSE(fs::exists(sat));
  EXPECT_FALSE(fs::exists(sat + ".tmp~"));
  const gss::test::CommandResult windowBadPath =
      gss::test::runCommand(ds.command("gss-window", dir + "/w.pos") + " --sat-status " + gss::test::shellQuote(badSat));
  EXPECT_EQ(windowBadPath.exitCode, 3) << windowBadPath.output;
  EXPECT_FALSE(fs::exists(dir + "/w.pos"));
}
