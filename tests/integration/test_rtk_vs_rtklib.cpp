// The RTK filter of the gssrtk CLI (forward and fbkf) against Debian's rnx2rtkp (RTKLIB 2.4.3)
// run in the test on the same files and settings (kinematic, L1+L2, elevation mask 15 deg, ratio 3,
// same systems): our fix rate must be at least RTKLIB's, and our fixed epochs must be within 1 cm
// horizontal / 2 cm vertical RMS of the truth (static sets, Spirent runs) or of RTKLIB's own fixed
// epochs (kinematic Fujisawa and GEONET 2005, which have no independent truth).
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
#include <vector>

#include "gss/gnss/geodesy.h"
#include "gss/gnss/time.h"
#include "test_paths.h"
#include "test_pos.h"
#include "test_process.h"

namespace fs = std::filesystem;
using gss::gnss::GpsTime;

namespace {

using Track = gss::test::PosTrack;  // key: GPST milliseconds
using gss::test::readGssPos;
using gss::test::readRtklibPos;

std::string quote(const std::string& s) { return gss::test::shellQuote(s); }

int runQuiet(const std::string& command) { return gss::test::runCommand(command).exitCode; }

std::string workDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gss_rtk_it_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d.string();
}

double fixRate(const Track& t) {
  std::size_t n = 0;
  for (const auto& [k, e] : t) n += e.q == 1;
  return t.empty() ? 0.0 : double(n) / double(t.size());
}

Eigen::Vector3d readXyz(const std::string& path) {
  std::ifstream f(path);
  Eigen::Vector3d v;
  f >> v.x() >> v.y() >> v.z();
  return v;
}

/** Truth as a function of GPST ms: static point, or linear interpolation of a CSV time series. */
struct Truth {
  bool isStatic = true;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::vector<std::pair<double, Eigen::Vector3d>> series;
  bool at(long long key, Eigen::Vector3d& out) const {
    if (isStatic) {
      out = point;
      return true;
    }
    const double t = double(key) / 1000.0;
    auto it = std::lower_bound(series.begin(), series.end(), t, [](const auto& a, double v) { return a.first < v; });
    if (it == series.begin() || it == series.end()) return false;
    const auto& b = *it;
    const auto& a = *(it - 1);
    out = a.second + (b.second - a.second) * ((t - a.first) / (b.first - a.first));
    return true;
  }
};

Truth readTruthCsv(const std::string& path) {
  Truth tr;
  tr.isStatic = false;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    int week = 0;
    double tow = 0;
    Eigen::Vector3d p;
    if (std::sscanf(line.c_str(), "%d,%lf,%lf,%lf,%lf", &week, &tow, &p.x(), &p.y(), &p.z()) == 5)
      tr.series.emplace_back(GpsTime::fromWeekTow(week, tow).toSecondsDouble(), p);
  }
  return tr;
}

struct Rms {
  double h = NAN, v = NAN;
  std::size_t n = 0;
};

/** H/V RMS of the fixed epochs of `ours` against a reference (truth, or another track's fixes). */
template <class RefFn>
Rms fixedRms(const Track& ours, RefFn ref) {
  double sh = 0, sv = 0;
  Rms r;
  for (const auto& [k, e] : ours) {
    Eigen::Vector3d t;
    if (e.q != 1 || !ref(k, t)) continue;
    const Eigen::Vector3d enu = gss::gnss::ecefToEnu(e.pos_m, t);
    sh += enu.x() * enu.x() + enu.y() * enu.y();
    sv += enu.z() * enu.z();
    ++r.n;
  }
  if (r.n) {
    r.h = std::sqrt(sh / double(r.n));
    r.v = std::sqrt(sv / double(r.n));
  }
  return r;
}

/** A copy of the Spirent Galileo nav file that RTKLIB 2.4.3 accepts: SISA 25 m -> 3.12 m and data
 *  source 263 -> 517 (see shared/datasets/README.md); the signals are unchanged. */
std::string rtklibGalileoNav(const std::string& original, const std::string& dir) {
  const std::string out = dir + "/galileo_for_rtklib.23L";
  std::ifstream in(original);
  std::ofstream o(out);
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (!header) {
      if (line.rfind("     2.500000000000D+01", 0) == 0) line.replace(0, 23, "     3.120000000000D+00");
      const std::size_t p = line.find(" 2.630000000000D+02");
      if (p == 23) line.replace(p, 19, " 5.170000000000D+02");
    }
    if (line.find("END OF HEADER") != std::string::npos) header = false;
    o << line << '\n';
  }
  return out;
}

struct Dataset {
  std::string name, rover, base, basePos;  // basePos "X Y Z" (empty: header position)
  std::vector<std::string> nav, rtklibNav;
  std::string systems;  // ours, e.g. "G,E,J"
  int navsys = 1;       // RTKLIB pos1-navsys mask
  Truth truth;
  bool hasTruth = false;
};

struct Outcome {
  Track ours, rtklib;
};

Outcome runBoth(const Dataset& d, bool combined) {
  const std::string dir = workDir(d.name + (combined ? "-fbkf" : "-fwd"));
  const std::string conf = dir + "/rtklib.conf";
  {
    // No blanks after '=' (Debian b34 ignores such values) and iono/trop explicitly on.
    std::ofstream c(conf);
    c << "pos1-navsys=" << d.navsys << "\npos1-ionoopt=brdc\npos1-tropopt=saas\n";
  }
  std::string rtkCmd = "rnx2rtkp -k " + quote(conf) + " -p 2 -f 2 -m 15 -v 3 -e " + (combined ? "-c " : "");
  std::string ourBase;
  if (!d.basePos.empty()) {
    rtkCmd += "-r " + d.basePos + " ";
    std::string comma = d.basePos;
    for (char& ch : comma)
      if (ch == ' ') ch = ',';
    ourBase = " --base-pos " + comma;
  }
  rtkCmd += "-o " + quote(dir + "/rtklib.pos") + " " + quote(d.rover) + " " + quote(d.base);
  for (const auto& n : d.rtklibNav) rtkCmd += " " + quote(n);
  EXPECT_EQ(runQuiet(rtkCmd), 0) << rtkCmd;

  std::string cmd = quote(gss::test::gssrtkExe()) + " solve --mode " + (combined ? "fbkf" : "forward") + " --rover " +
                    quote(d.rover) + " --base " + quote(d.base) + " --out " + quote(dir + "/ours.pos") +
                    " --systems " + d.systems + " --freqs 2 --elmask 15 --ratio 3" + ourBase;
  for (const auto& n : d.nav) cmd += " --nav " + quote(n);
  EXPECT_EQ(runQuiet(cmd), 0) << cmd;
  return {readGssPos(dir + "/ours.pos"), readRtklibPos(dir + "/rtklib.pos")};
}

void check(const Dataset& d, bool combined) {
  SCOPED_TRACE(d.name + (combined ? " fbkf" : " forward"));
  const Outcome o = runBoth(d, combined);
  ASSERT_FALSE(o.ours.empty());
  ASSERT_FALSE(o.rtklib.empty());
  const double ours = fixRate(o.ours), theirs = fixRate(o.rtklib);
  Rms rms;
  if (d.hasTruth) {
    rms = fixedRms(o.ours, [&](long long k, Eigen::Vector3d& t) { return d.truth.at(k, t); });
  } else {
    rms = fixedRms(o.ours, [&](long long k, Eigen::Vector3d& t) {
      const auto it = o.rtklib.find(k);
      if (it == o.rtklib.end() || it->second.q != 1) return false;
      t = it->second.pos_m;
      return true;
    });
  }
  std::printf("[ rtk-vs-rtklib ] %-22s %-7s fix ours %5.1f %%  rtklib %5.1f %%  fixed H %.2f cm V %.2f cm (n=%zu, vs %s)\n",
              d.name.c_str(), combined ? "fbkf" : "forward", 100 * ours, 100 * theirs, 100 * rms.h, 100 * rms.v, rms.n,
              d.hasTruth ? "truth" : "rtklib fixes");
  EXPECT_GE(ours, theirs);
  ASSERT_GT(rms.n, 0u);
  EXPECT_LT(rms.h, 0.01);
  EXPECT_LT(rms.v, 0.02);
}

std::string data(const std::string& rel) { return gss::test::datasetPath(rel); }

Dataset nagoya() {
  Dataset d{"static-1m-nagoya", data("static-1m-nagoya-2024/rover.obs"), data("static-1m-nagoya-2024/base.obs"), "",
            {data("static-1m-nagoya-2024/base.nav")}, {}, "G,E,J", 25, {}, true};
  const Eigen::Vector3d b = readXyz(data("static-1m-nagoya-2024/base.xyz"));
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.4f %.4f %.4f", b.x(), b.y(), b.z());
  d.basePos = buf;
  d.rtklibNav = d.nav;
  d.truth.point = readXyz(data("static-1m-nagoya-2024/truth.xyz"));
  return d;
}

std::string xyzText(const std::string& path) {
  const Eigen::Vector3d b = readXyz(path);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.4f %.4f %.4f", b.x(), b.y(), b.z());
  return buf;
}

Dataset fujisawaStatic() {
  const std::string p = "static-5km-fujisawa-2021/";
  Dataset d{"static-5km-fujisawa", data(p + "SEPT078M1.21O"), data(p + "3034078M1.21O"), xyzText(data(p + "base.xyz")),
            {data(p + "SEPT078M.21P")}, {data(p + "SEPT078M.21P")}, "G,E,J", 25, {}, true};
  d.truth.point = readXyz(data(p + "truth.xyz"));
  return d;
}

Dataset fujisawaKinematic() {
  const std::string p = "kinematic-5km-fujisawa-2021/";
  return {"kinematic-5km-fujisawa", data(p + "SEPT265G.21O"), data(p + "3034265G.21O"), xyzText(data(p + "base.xyz")),
          {data(p + "SEPT2650.21P")}, {data(p + "SEPT2650.21P")}, "G,E,J", 25, {}, false};
}

Dataset geonet() {
  // No published base coordinates: both programs use the base header's APPROX POSITION.
  const std::string p = "static-3km-geonet-2005/";
  return {"static-3km-geonet-2005", data(p + "07590920.05o"), data(p + "30400920.05o"),
          "-3978242.4348 3382841.1715 3649902.7667", {data(p + "07590920.05n")}, {data(p + "07590920.05n")}, "G", 1,
          {}, false};
}

Dataset spirent(bool dynamic) {
  const std::string p = "sim-spirent-stuttgart-2023/";
  Dataset d{dynamic ? "spirent-dynamic" : "spirent-static-2km",
            data(p + (dynamic ? "Rover-dynamic_MO_Spirent.obs" : "Rover-static-2km-east_MO_Spirent.obs")),
            data(p + "Base-static_MO_Spirent.obs"), xyzText(data(p + "base.xyz")),
            {data(p + "RINEX_GN_Spirent.23N"), data(p + "RINEX_EN_Spirent.23L")}, {}, "G,E", 9, {}, true};
  d.rtklibNav = {data(p + "RINEX_GN_Spirent.23N"), rtklibGalileoNav(data(p + "RINEX_EN_Spirent.23L"), workDir("nav"))};
  if (dynamic) d.truth = readTruthCsv(data(p + "truth-dynamic.csv"));
  else d.truth.point = readXyz(data(p + "truth-static.xyz"));
  return d;
}

#define RTK_CASE(NAME, MAKE, FILE)                          \
  TEST(RtkVsRtklib, NAME##Forward) {                        \
    GSS_REQUIRE_RNX2RTKP();                                 \
    GSS_REQUIRE_DATASET(probe, FILE);                       \
    check(MAKE, false);                                     \
  }                                                         \
  TEST(RtkVsRtklib, NAME##Fbkf) {                           \
    GSS_REQUIRE_RNX2RTKP();                                 \
    GSS_REQUIRE_DATASET(probe, FILE);                       \
    check(MAKE, true);                                      \
  }

RTK_CASE(StaticNagoya, nagoya(), "static-1m-nagoya-2024/rover.obs")
RTK_CASE(StaticFujisawa, fujisawaStatic(), "static-5km-fujisawa-2021/SEPT078M1.21O")
RTK_CASE(KinematicFujisawa, fujisawaKinematic(), "kinematic-5km-fujisawa-2021/SEPT265G.21O")
RTK_CASE(StaticGeonet2005, geonet(), "static-3km-geonet-2005/07590920.05o")
RTK_CASE(SpirentDynamic, spirent(true), "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs")
RTK_CASE(SpirentStatic, spirent(false), "sim-spirent-stuttgart-2023/Rover-static-2km-east_MO_Spirent.obs")

TEST(RtkCli, BackwardModeRunsAndRejectsMissingBase) {
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  const std::string dir = workDir("cli");
  const std::string base = data("static-1m-nagoya-2024/base.obs"), nav = data("static-1m-nagoya-2024/base.nav");
  const std::string exe = quote(gss::test::gssrtkExe());
  EXPECT_EQ(runQuiet(exe + " solve --mode forward --rover " + quote(rover) + " --nav " + quote(nav) + " --out " +
                     quote(dir + "/x.pos")),
            2);
  EXPECT_FALSE(fs::exists(dir + "/x.pos"));
  EXPECT_EQ(runQuiet(exe + " solve --mode backward --rover " + quote(rover) + " --base " + quote(base) + " --nav " +
                     quote(nav) + " --out " + quote(dir + "/b.pos") + " --base-pos " + "-3817681.1213,3562839.4311,3650159.1593" +
                     " --set rtk.armode=continuous"),
            0);
  const Track t = readGssPos(dir + "/b.pos");
  EXPECT_EQ(t.size(), 301u);
  EXPECT_GT(fixRate(t), 0.95);
  EXPECT_EQ(runQuiet(exe + " solve --mode fbkf --rover " + quote(rover) + " --base " + quote(base) + " --nav " + quote(nav) +
                     " --out " + quote(dir + "/c.pos") + " --set rtk.no_such_key=1"),
            2);
}

TEST(RtkCli, DefaultIniHoldsTheBuiltInDefaults) {
  // config/default.ini documents every [rtk] key with its default: loading it must change nothing.
  GSS_REQUIRE_DATASET(rover, "kinematic-5km-fujisawa-2021/SEPT265G.21O");
  const std::string dir = workDir("ini"), p = "kinematic-5km-fujisawa-2021/";
  const std::string exe = quote(gss::test::gssrtkExe());
  const std::string common = " solve --mode fbkf --rover " + quote(rover) + " --base " + quote(data(p + "3034265G.21O")) +
                             " --nav " + quote(data(p + "SEPT2650.21P")) + " --base-pos -3959400.631,3385704.533,3667523.111";
  ASSERT_EQ(runQuiet(exe + common + " --out " + quote(dir + "/a.pos")), 0);
  ASSERT_EQ(runQuiet(exe + common + " --config " + quote(gss::test::sourceDir() + "/config/default.ini") + " --out " +
                     quote(dir + "/b.pos")),
            0);
  std::ifstream a(dir + "/a.pos"), b(dir + "/b.pos");
  std::string la, lb;
  std::size_t records = 0;
  while (std::getline(a, la) && std::getline(b, lb)) {
    if (la.empty() || la[0] == '%') continue;
    EXPECT_EQ(la, lb);
    ++records;
  }
  EXPECT_EQ(records, 360u);
}

}  // namespace
