// SPP of the gssrtk CLI against Debian's rnx2rtkp (RTKLIB 2.4.3) run on the same files and options,
// and against the published truth of the static sets. Also the CLI's error behaviour.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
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

namespace fs = std::filesystem;
using gss::gnss::GpsTime;

namespace {

struct RunResult {
  int exitCode = -1;
  std::string stderrText;
  double seconds = 0;
};

std::string quote(const std::string& s) { return "'" + s + "'"; }

RunResult run(const std::string& command, const std::string& workDir) {
  const std::string errFile = workDir + "/stderr.txt";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system((command + " 2>" + quote(errFile) + " >/dev/null").c_str());
  RunResult r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(errFile);
  std::stringstream ss;
  ss << f.rdbuf();
  r.stderrText = ss.str();
  return r;
}

std::string makeWorkDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gss_spp_it_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d.string();
}

/** Solution epochs: GPST milliseconds -> ECEF and Q. */
using Track = gss::test::PosTrack;
using gss::test::readGssPos;
using gss::test::readRtklibPos;

struct AzElDeg {
  double az = 0, el = 0;
};
/** Key: whole GPST second of the epoch + satellite. */
using SatGeometry = std::map<std::pair<long long, std::string>, AzElDeg>;

SatGeometry readRtklibSatStatus(const std::string& path) {
  SatGeometry g;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("$SAT,", 0) != 0) continue;
    int week = 0, frq = 0;
    double tow = 0;
    char sat[8] = {};
    AzElDeg ae;
    if (std::sscanf(line.c_str(), "$SAT,%d,%lf,%3[^,],%d,%lf,%lf", &week, &tow, sat, &frq, &ae.az, &ae.el) == 6)
      g[{std::llround(GpsTime::fromWeekTow(week, tow).toSecondsDouble()), sat}] = ae;
  }
  return g;
}

SatGeometry readGssSatStatus(const std::string& path) {
  SatGeometry g;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    int week = 0, used = 0;
    double tow = 0;
    char sat[8] = {};
    AzElDeg ae;
    if (std::sscanf(line.c_str(), "%d,%lf,%3[^,],%d,%lf,%lf", &week, &tow, sat, &used, &ae.az, &ae.el) == 6)
      g[{std::llround(GpsTime::fromWeekTow(week, tow).toSecondsDouble()), sat}] = ae;
  }
  return g;
}

Eigen::Vector3d readXyz(const std::string& path) {
  std::ifstream f(path);
  Eigen::Vector3d p;
  f >> p.x() >> p.y() >> p.z();
  return p;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
  return v[i];
}

/** Copy of a RINEX 3 navigation file without Galileo F/NAV records (data-source bit 8), for the
 *  peer only. rnx2rtkp b34 picks, among I/NAV and F/NAV records of the same toe, whichever comes
 *  last, and then applies BGD(E5b/E1), which F/NAV records leave at 0: its E1 ranges then go
 *  uncorrected for those satellites. With I/NAV only it applies BGD(E5b/E1) like we do (OS SIS ICD
 *  5.1.5), so the comparison is like for like. Other files are copied unchanged. */
std::string navForPeer(const std::string& nav, const std::string& dir) {
  std::ifstream in(nav);
  const std::string copy = dir + "/peer_" + fs::path(nav).filename().string();
  std::ofstream out(copy);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  std::size_t i = 0;
  for (; i < lines.size(); ++i) {
    out << lines[i] << "\n";
    if (lines[i].find("END OF HEADER") != std::string::npos) break;
  }
  const bool rinex3 = !lines.empty() && lines[0].size() > 9 && lines[0][5] == '3';
  for (++i; i < lines.size(); ++i) {
    if (rinex3 && lines[i][0] == 'E' && i + 7 < lines.size() && lines[i + 5].size() >= 42) {
      std::string ds = lines[i + 5].substr(23, 19);
      std::replace(ds.begin(), ds.end(), 'D', 'E');
      if ((long(std::strtod(ds.c_str(), nullptr)) & 256) != 0) {
        i += 7;
        continue;
      }
      for (int k = 0; k < 7; ++k) out << lines[i++] << "\n";
    }
    out << lines[i] << "\n";
  }
  return copy;
}

struct Dataset {
  std::string name;
  std::string obs;                ///< relative to datasets/
  std::vector<std::string> navs;  ///< relative to datasets/
  int navsys = 0;                 ///< RTKLIB pos1-navsys bit mask
  std::string systems;            ///< gssrtk --systems
  std::string truth;              ///< relative; empty when no static truth
};

std::ostream& operator<<(std::ostream& os, const Dataset& d) { return os << d.name; }

const std::vector<Dataset>& datasets() {
  static const std::vector<Dataset> d = {
      {"nagoya_rover", "static-1m-nagoya-2024/rover.obs", {"static-1m-nagoya-2024/base.nav"}, 61, "G,R,E,C,J",
       "static-1m-nagoya-2024/truth.xyz"},
      {"nagoya_base", "static-1m-nagoya-2024/base.obs", {"static-1m-nagoya-2024/base.nav"}, 61, "G,R,E,C,J",
       "static-1m-nagoya-2024/base.xyz"},
      {"fujisawa_static_rover", "static-5km-fujisawa-2021/SEPT078M1.21O", {"static-5km-fujisawa-2021/SEPT078M.21P"}, 25,
       "G,E,J", "static-5km-fujisawa-2021/truth.xyz"},
      {"fujisawa_static_base", "static-5km-fujisawa-2021/3034078M1.21O", {"static-5km-fujisawa-2021/SEPT078M.21P"}, 25,
       "G,E,J", "static-5km-fujisawa-2021/base.xyz"},
      {"fujisawa_kinematic_rover", "kinematic-5km-fujisawa-2021/SEPT265G.21O",
       {"kinematic-5km-fujisawa-2021/SEPT2650.21P"}, 25, "G,E,J", ""},
      {"fujisawa_kinematic_base", "kinematic-5km-fujisawa-2021/3034265G.21O",
       {"kinematic-5km-fujisawa-2021/SEPT2650.21P"}, 25, "G,E,J", "kinematic-5km-fujisawa-2021/base.xyz"},
      {"geonet_rover", "static-3km-geonet-2005/07590920.05o", {"static-3km-geonet-2005/07590920.05n"}, 1, "G", ""},
      {"geonet_base", "static-3km-geonet-2005/30400920.05o", {"static-3km-geonet-2005/30400920.05n"}, 1, "G", ""},
      // Spirent: rnx2rtkp drops Galileo on this nav data (see datasets/README.md), so compare GPS only.
      {"spirent_static_rover", "sim-spirent-stuttgart-2023/Rover-static-2km-east_MO_Spirent.obs",
       {"sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N"}, 1, "G", "sim-spirent-stuttgart-2023/truth-static.xyz"},
      {"spirent_dynamic_rover", "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs",
       {"sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N"}, 1, "G", ""},
      {"spirent_base", "sim-spirent-stuttgart-2023/Base-static_MO_Spirent.obs",
       {"sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N"}, 1, "G", "sim-spirent-stuttgart-2023/base.xyz"},
  };
  return d;
}

class SppVsRtklib : public ::testing::TestWithParam<Dataset> {};

}  // namespace

TEST_P(SppVsRtklib, PositionsAzElAndTruth) {
  const Dataset& ds = GetParam();
  GSS_REQUIRE_DATASET(obs, ds.obs);
  GSS_REQUIRE_RNX2RTKP();
  std::vector<std::string> navs;
  for (const std::string& n : ds.navs) {
    GSS_REQUIRE_DATASET(nav, n);
    navs.push_back(nav);
  }
  const std::string dir = makeWorkDir(ds.name);

  // Peer: rnx2rtkp -p 0 -m 15 -e -y 2 with the systems chosen through a conf file (-sys is broken).
  // A -k file resets the iono/tropo options to "off", so they are set there too (Klobuchar and
  // Saastamoinen, like ours). b34 reads enum values only without a blank after '='.
  const std::string conf = dir + "/rtk.conf";
  std::ofstream(conf) << "pos1-navsys=" << ds.navsys << "\npos1-ionoopt=brdc\npos1-tropopt=saas\n";
  const std::string rtkPos = dir + "/rtk.pos";
  std::string cmd = "rnx2rtkp -k " + quote(conf) + " -p 0 -m 15 -e -y 2 -o " + quote(rtkPos) + " " + quote(obs);
  for (const std::string& n : navs) cmd += " " + quote(navForPeer(n, dir));
  const RunResult peer = run(cmd, dir);
  ASSERT_EQ(peer.exitCode, 0) << cmd << "\n" << peer.stderrText;

  // Ours, through the CLI.
  const std::string gssPos = dir + "/gss.pos", gssSat = dir + "/gss.sat.csv";
  cmd = quote(gss::test::gssrtkExe()) + " solve --mode spp --rover " + quote(obs) + " --out " + quote(gssPos) +
        " --systems " + ds.systems + " --elmask 15 --sat-status " + quote(gssSat);
  for (const std::string& n : navs) cmd += " --nav " + quote(n);
  const RunResult ours = run(cmd, dir);
  ASSERT_EQ(ours.exitCode, 0) << cmd << "\n" << ours.stderrText;

  const Track theirs = readRtklibPos(rtkPos), mine = readGssPos(gssPos);
  ASSERT_GT(theirs.size(), 10u);
  std::vector<double> diff3d;
  for (const auto& [t_ms, e] : theirs) {
    auto it = mine.lower_bound(t_ms - 10);
    if (it == mine.end() || std::llabs(it->first - t_ms) > 10) continue;
    diff3d.push_back((it->second.pos_m - e.pos_m).norm());
  }
  const double median = quantile(diff3d, 0.5), p95 = quantile(diff3d, 0.95);
  std::printf("[%s] epochs: rtklib %zu, gssrtk %zu, common %zu; 3-D diff median %.3f m, p95 %.3f m; "
              "wall time rnx2rtkp %.3f s, gssrtk %.3f s\n",
              ds.name.c_str(), theirs.size(), mine.size(), diff3d.size(), median, p95, peer.seconds, ours.seconds);
  RecordProperty("median_3d_m", std::to_string(median));
  RecordProperty("p95_3d_m", std::to_string(p95));
  EXPECT_GE(diff3d.size(), theirs.size() * 9 / 10) << "too few common epochs";
  EXPECT_LT(median, 0.3);
  EXPECT_LT(p95, 1.0);

  // Azimuth/elevation against the $SAT lines of the .pos.stat file (printed there with 0.1 deg resolution,
  // so the tolerance is 0.01 deg plus the 0.05 deg rounding of the peer's value).
  const SatGeometry theirGeo = readRtklibSatStatus(rtkPos + ".stat"), myGeo = readGssSatStatus(gssSat);
  std::size_t compared = 0, bad = 0;
  double worst = 0;
  for (const auto& [key, ae] : theirGeo) {
    const auto it = myGeo.find(key);
    if (it == myGeo.end()) continue;
    double daz = std::fabs(it->second.az - ae.az);
    daz = std::min(daz, 360.0 - daz) * std::cos(ae.el * M_PI / 180.0);  // azimuth error as an angle on the sky
    const double d = std::max(daz, std::fabs(it->second.el - ae.el));
    worst = std::max(worst, d);
    ++compared;
    if (d > 0.05 + 0.01) ++bad;
  }
  std::printf("[%s] az/el: %zu satellite-epochs compared, worst %.4f deg\n", ds.name.c_str(), compared, worst);
  EXPECT_GE(compared, theirGeo.size() * 9 / 10);
  EXPECT_EQ(bad, 0u) << "worst " << worst << " deg";

  if (!ds.truth.empty()) {
    GSS_REQUIRE_DATASET(truthFile, ds.truth);
    const Eigen::Vector3d truth = readXyz(truthFile);
    const Eigen::Matrix3d R = gss::gnss::ecefToEnuRotation(gss::gnss::ecefToGeodetic(truth));
    double ss = 0, ssUp = 0;
    for (const auto& [t_ms, e] : mine) {
      const Eigen::Vector3d enu = R * (e.pos_m - truth);
      ss += enu.head<2>().squaredNorm();
      ssUp += enu.z() * enu.z();
    }
    const double rmsH = std::sqrt(ss / double(mine.size())), rmsU = std::sqrt(ssUp / double(mine.size()));
    std::printf("[%s] against truth: horizontal RMS %.3f m, vertical RMS %.3f m\n", ds.name.c_str(), rmsH, rmsU);
    EXPECT_LT(rmsH, 3.0);
  }
}

INSTANTIATE_TEST_SUITE_P(AllDatasets, SppVsRtklib, ::testing::ValuesIn(datasets()),
                         [](const ::testing::TestParamInfo<Dataset>& i) { return i.param.name; });

TEST(SppCli, SpirentWithGalileoMeetsTruth) {
  // rnx2rtkp cannot use these Galileo satellites; we must, and stay within the truth requirement.
  GSS_REQUIRE_DATASET(obs, "sim-spirent-stuttgart-2023/Rover-static-2km-east_MO_Spirent.obs");
  GSS_REQUIRE_DATASET(gps, "sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N");
  GSS_REQUIRE_DATASET(gal, "sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L");
  GSS_REQUIRE_DATASET(truthFile, "sim-spirent-stuttgart-2023/truth-static.xyz");
  const std::string dir = makeWorkDir("spirent_ge"), out = dir + "/ge.pos", sat = dir + "/ge.sat.csv";
  const RunResult r = run(quote(gss::test::gssrtkExe()) + " solve --rover " + quote(obs) + " --nav " + quote(gps) +
                              " --nav " + quote(gal) + " --out " + quote(out) + " --systems G,E --sat-status " + quote(sat),
                          dir);
  ASSERT_EQ(r.exitCode, 0) << r.stderrText;
  std::ifstream f(sat);
  std::string line;
  std::size_t galileoUsed = 0;
  while (std::getline(f, line))
    if (line.find(",E") != std::string::npos && line.find(",1,") != std::string::npos) ++galileoUsed;
  EXPECT_GT(galileoUsed, 1000u);
  const Track mine = readGssPos(out);
  ASSERT_GT(mine.size(), 500u);
  const Eigen::Vector3d truth = readXyz(truthFile);
  const Eigen::Matrix3d R = gss::gnss::ecefToEnuRotation(gss::gnss::ecefToGeodetic(truth));
  double ss = 0;
  for (const auto& [t_ms, e] : mine) ss += (R * (e.pos_m - truth)).head<2>().squaredNorm();
  const double rmsH = std::sqrt(ss / double(mine.size()));
  std::printf("[spirent_static G+E] horizontal RMS against truth %.3f m\n", rmsH);
  EXPECT_LT(rmsH, 3.0);
}

TEST(SppCli, MissingInputFileIsExit3AndNamesTheFile) {
  GSS_REQUIRE_DATASET(nav, "static-1m-nagoya-2024/base.nav");
  const std::string dir = makeWorkDir("missing"), out = dir + "/x.pos";
  const std::string missing = dir + "/no-such-rover.obs";
  const RunResult r = run(quote(gss::test::gssrtkExe()) + " solve --rover " + quote(missing) + " --nav " + quote(nav) +
                              " --out " + quote(out),
                          dir);
  EXPECT_EQ(r.exitCode, 3) << r.stderrText;
  EXPECT_NE(r.stderrText.find(missing), std::string::npos) << r.stderrText;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tmp~"));
  // A missing navigation file too.
  GSS_REQUIRE_DATASET(obs, "static-1m-nagoya-2024/rover.obs");
  const RunResult r2 = run(quote(gss::test::gssrtkExe()) + " solve --rover " + quote(obs) + " --nav " +
                               quote(dir + "/none.nav") + " --out " + quote(out),
                           dir);
  EXPECT_EQ(r2.exitCode, 3);
  EXPECT_NE(r2.stderrText.find(dir + "/none.nav"), std::string::npos) << r2.stderrText;
  EXPECT_FALSE(fs::exists(out));
}

TEST(SppCli, InvalidNavigationFileIsExit3WithNothingLeftBehind) {
  GSS_REQUIRE_DATASET(obs, "static-1m-nagoya-2024/rover.obs");
  const std::string dir = makeWorkDir("invalid"), out = dir + "/x.pos", bad = dir + "/garbage.nav";
  std::ofstream(bad) << "this is not a RINEX navigation file\n";
  const RunResult r = run(quote(gss::test::gssrtkExe()) + " solve --rover " + quote(obs) + " --nav " + quote(bad) +
                              " --out " + quote(out),
                          dir);
  EXPECT_EQ(r.exitCode, 3) << r.stderrText;
  EXPECT_NE(r.stderrText.find(bad + ":"), std::string::npos) << r.stderrText;
  EXPECT_FALSE(fs::exists(out));
}

TEST(SppCli, NoSolutionIsExit4WithNothingLeftBehind) {
  // 2005 ephemerides cannot position a 2024 recording.
  GSS_REQUIRE_DATASET(obs, "static-1m-nagoya-2024/rover.obs");
  GSS_REQUIRE_DATASET(nav, "static-3km-geonet-2005/07590920.05n");
  const std::string dir = makeWorkDir("nosolution"), out = dir + "/x.pos", sat = dir + "/x.csv";
  const RunResult r = run(quote(gss::test::gssrtkExe()) + " solve --rover " + quote(obs) + " --nav " + quote(nav) +
                              " --out " + quote(out) + " --sat-status " + quote(sat),
                          dir);
  EXPECT_EQ(r.exitCode, 4) << r.stderrText;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".tmp~"));
  EXPECT_FALSE(fs::exists(sat));
}

TEST(SppCli, UsageErrorsAreExit2) {
  const std::string dir = makeWorkDir("usage"), exe = quote(gss::test::gssrtkExe());
  EXPECT_EQ(run(exe + " solve --rover a.obs --nav b.nav --out c.pos --bogus 1", dir).exitCode, 2);
  EXPECT_EQ(run(exe + " solve --nav b.nav --out c.pos", dir).exitCode, 2);
  EXPECT_EQ(run(exe + " solve --rover a.obs --nav b.nav --out c.pos --elmask abc", dir).exitCode, 2);
  EXPECT_EQ(run(exe + " solve --rover a.obs --nav b.nav --out c.pos --set spp.no_such_key=1", dir).exitCode, 2);
  EXPECT_EQ(run(exe + " solve --rover a.obs --nav b.nav --out c.pos --base-pos 1,2", dir).exitCode, 2);
  EXPECT_EQ(run(exe + " frobnicate", dir).exitCode, 2);
  EXPECT_EQ(run(exe, dir).exitCode, 2);
  // gss-window: a window shorter than 3 epochs or not a whole number, --window with another mode.
  for (const char* bad : {"2", "0", "-4", "10.5", "abc"}) {
    const RunResult r = run(exe + " solve --rover a.obs --nav b.nav --out c.pos --mode gss-window --window " + bad, dir);
    EXPECT_EQ(r.exitCode, 2) << bad;
    EXPECT_NE(r.stderrText.find("--window"), std::string::npos) << r.stderrText;
  }
  const RunResult otherMode = run(exe + " solve --rover a.obs --nav b.nav --out c.pos --mode fbkf --window 10", dir);
  EXPECT_EQ(otherMode.exitCode, 2);
  EXPECT_NE(otherMode.stderrText.find("--window is an option of --mode gss-window"), std::string::npos) << otherMode.stderrText;
  {  // gss-window writes it too (test_rtk_sat_status.cpp): here the inputs are missing, so no file
    const RunResult rtkSatStatus =
        run(exe + " solve --rover a.obs --base d.obs --nav b.nav --out c.pos --mode gss-window --sat-status s.csv", dir);
    EXPECT_EQ(rtkSatStatus.exitCode, 3) << rtkSatStatus.stderrText;
    EXPECT_FALSE(fs::exists(dir + "/s.csv"));
    EXPECT_FALSE(fs::exists(dir + "/s.csv.tmp~"));
  }
  const RunResult noBase = run(exe + " solve --rover a.obs --nav b.nav --out c.pos --mode gss-window --window 10", dir);
  EXPECT_EQ(noBase.exitCode, 2);
  EXPECT_NE(noBase.stderrText.find("--mode gss-window needs --base"), std::string::npos) << noBase.stderrText;
  EXPECT_EQ(run(exe + " convert x", dir).exitCode, 2);
  EXPECT_EQ(run(exe + " --help", dir).exitCode, 0);
  EXPECT_EQ(run(exe + " solve --help", dir).exitCode, 0);
  EXPECT_FALSE(fs::exists(dir + "/c.pos"));
}

TEST(SppCli, ConfigFileErrorsNameFileAndLine) {
  GSS_REQUIRE_DATASET(obs, "static-1m-nagoya-2024/rover.obs");
  GSS_REQUIRE_DATASET(nav, "static-1m-nagoya-2024/base.nav");
  const std::string dir = makeWorkDir("config"), ini = dir + "/bad.ini", out = dir + "/x.pos";
  std::ofstream(ini) << "# test\n[spp]\nelmask = 15\nerr_a = lots\n";
  const RunResult r = run(quote(gss::test::gssrtkExe()) + " solve --rover " + quote(obs) + " --nav " + quote(nav) +
                              " --out " + quote(out) + " --config " + quote(ini),
                          dir);
  EXPECT_EQ(r.exitCode, 3) << r.stderrText;
  EXPECT_NE(r.stderrText.find(ini + ":4:"), std::string::npos) << r.stderrText;
  EXPECT_FALSE(fs::exists(out));
  // A good file plus --set override: elmask 30 leaves fewer satellites than the default 15.
  const std::string good = dir + "/good.ini", out15 = dir + "/e15.pos", out30 = dir + "/e30.pos";
  std::ofstream(good) << "[spp]\nelmask = 15 ; degrees\nsystems = G,E\n";
  const std::string base = quote(gss::test::gssrtkExe()) + " solve --rover " + quote(obs) + " --nav " + quote(nav) +
                           " --config " + quote(good);
  ASSERT_EQ(run(base + " --out " + quote(out15), dir).exitCode, 0);
  ASSERT_EQ(run(base + " --set spp.elmask=30 --out " + quote(out30), dir).exitCode, 0);
  const auto nsOf = [](const std::string& path) {
    std::ifstream f(path);
    std::string line;
    while (std::getline(f, line))
      if (!line.empty() && line[0] != '%') {
        std::istringstream in(line);
        double v;
        for (int i = 0; i < 6; ++i) in >> v;
        int ns = 0;
        in >> ns;
        return ns;
      }
    return -1;
  };
  EXPECT_GT(nsOf(out15), nsOf(out30));
  EXPECT_GT(nsOf(out30), 4);
}
