// `gssrtk solve --out ...` with every output format at once on static-1m-nagoya-2024 (fbkf), checked
// with the peers: Debian's pos2kml reads our llh .pos (and our NMEA) at the same points as our xyz
// .pos; rawlog-edit --info counts the CObservationGPS epochs of the rawlog; gssrtk eval scores the
// .pos against our NMEA at zero error and the llh .pos exactly like the xyz .pos. Then the CLI
// contract: formats from extensions, --format, --origin, usage errors, nothing left on failure.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "test_paths.h"
#include "test_process.h"

namespace {

using gss::test::jsonNumber;

namespace fs = std::filesystem;

struct Result {
  int exitCode = -1;
  std::string out;  // stdout + stderr
};

Result run(const std::string& cmd) {
  Result r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

fs::path workDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gss_outputs_cli_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool haveTool(const char* name) { return std::system((std::string("command -v ") + name + " >/dev/null 2>&1").c_str()) == 0; }

#define GSS_REQUIRE_TOOL(name, package)                                                           \
  if (!haveTool(name)) {                                                                          \
    if (::gss::test::runningInCi()) FAIL() << name " not installed in CI";                        \
    GTEST_SKIP() << name " not installed (apt-get install " package ")";                          \
  }

/** Rows of an xyz .pos as ECEF points. */
std::vector<Eigen::Vector3d> posRows(const std::string& path) {
  std::vector<Eigen::Vector3d> rows;
  std::istringstream in(readAll(path));
  for (std::string l; std::getline(in, l);) {
    if (l.empty() || l[0] == '%') continue;
    std::istringstream f(l);
    int week;
    double tow, x, y, z;
    if (f >> week >> tow >> x >> y >> z) rows.emplace_back(x, y, z);
  }
  return rows;
}

/** The "lon,lat,h" of the epoch points of a pos2kml KML: the Points of its "Rover Position" folder
 *  (it adds the header's "ref pos" as a "Reference Position" Placemark after it). */
std::vector<Eigen::Vector3d> kmlPoints(const std::string& path) {
  std::vector<Eigen::Vector3d> pts;
  const std::string kml = readAll(path);
  const std::string tag = "<Point>";
  const std::size_t begin = kml.find("<name>Rover Position</name>"), end = kml.find("</Folder>", begin);
  if (begin == std::string::npos) return pts;
  for (std::size_t at = kml.find(tag, begin); at < end; at = kml.find(tag, at + 1)) {
    const std::size_t c = kml.find("<coordinates>", at) + 13;
    double lon, lat, h;
    if (std::sscanf(kml.c_str() + c, "%lf,%lf,%lf", &lon, &lat, &h) == 3) pts.emplace_back(lon, lat, h);
  }
  return pts;
}


struct Nagoya {
  std::string rover, base, nav, truth, basePos;
};

/** The fbkf solve of static-1m-nagoya-2024 with all nine outputs, run once for the tests below. */
class OutputsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string d = gss::test::datasetPath("static-1m-nagoya-2024");
    if (d.empty()) return;
    data_ = {d + "/rover.obs", d + "/base.obs", d + "/base.nav", d + "/truth.xyz", ""};
    std::istringstream b(readAll(d + "/base.xyz"));
    double x, y, z;
    b >> x >> y >> z;
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f", x, y, z);
    data_.basePos = buf;
    dir_ = workDir("all").string();
    std::string outs;
    for (const char* n : {"s.pos", "s.llh.pos", "s.csv", "s.tum", "s.kml", "s.geojson", "s.nmea", "s.rawlog", "s.pose3d"})
      outs += " --out " + dir_ + "/" + n;
    solve_ = run(gss::test::gssrtkExe() + " solve --mode fbkf --rover " + data_.rover + " --base " + data_.base +
                 " --nav " + data_.nav + " --base-pos " + data_.basePos + outs);
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(fs::path(dir_).parent_path(), ec);
  }
  void SetUp() override {
    if (dir_.empty()) {
      if (gss::test::runningInCi()) FAIL() << "shared dataset static-1m-nagoya-2024 missing in CI";
      GTEST_SKIP() << "shared dataset static-1m-nagoya-2024 not found (set GSS_SHARED_DIR)";
    }
    ASSERT_EQ(solve_.exitCode, 0) << solve_.out;
  }
  static std::string file(const std::string& name) { return dir_ + "/" + name; }

  static inline Nagoya data_;
  static inline std::string dir_;
  static inline Result solve_;
};

}  // namespace

TEST_F(OutputsCli, EveryOutputWrittenAndNoTemporaryLeft) {
  for (const char* n : {"s.pos", "s.llh.pos", "s.csv", "s.tum", "s.kml", "s.geojson", "s.nmea", "s.rawlog", "s.pose3d"}) {
    EXPECT_TRUE(fs::exists(file(n))) << n;
    EXPECT_GT(fs::file_size(file(n)), 1000u) << n;
  }
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  EXPECT_EQ(posRows(file("s.pos")).size(), 301u);
  // CSV origin is the base position by default.
  EXPECT_NE(readAll(file("s.csv")).find("(base position)"), std::string::npos);
}

TEST_F(OutputsCli, Pos2kmlReadsOurLlhPosAtTheXyzPoints) {
  GSS_REQUIRE_TOOL("pos2kml", "rtklib");
  ASSERT_EQ(run("pos2kml -a -o " + file("llh.kml") + " " + file("s.llh.pos")).exitCode, 0);
  ASSERT_EQ(run("pos2kml -a -o " + file("xyz.kml") + " " + file("s.pos")).exitCode, 0);
  const auto rows = posRows(file("s.pos"));
  const auto llh = kmlPoints(file("llh.kml")), xyz = kmlPoints(file("xyz.kml"));
  ASSERT_EQ(llh.size(), rows.size());
  ASSERT_EQ(xyz.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const gss::gnss::Geodetic g = gss::gnss::ecefToGeodetic(rows[i]);
    EXPECT_NEAR(llh[i].x(), g.lon_rad * gss::gnss::kRadToDeg, 2e-9) << i;  // pos2kml prints 9 decimals
    EXPECT_NEAR(llh[i].y(), g.lat_rad * gss::gnss::kRadToDeg, 2e-9) << i;
    EXPECT_NEAR(llh[i].z(), g.height_m, 1.5e-3) << i;  // -a: ellipsoidal height, 3 decimals
    EXPECT_NEAR(llh[i].y(), xyz[i].y(), 2e-9) << i;
  }
}

TEST_F(OutputsCli, Pos2kmlReadsOurNmea) {
  GSS_REQUIRE_TOOL("pos2kml", "rtklib");
  ASSERT_EQ(run("pos2kml -a -o " + file("nmea.kml") + " " + file("s.nmea")).exitCode, 0);
  const auto pts = kmlPoints(file("nmea.kml"));
  const auto rows = posRows(file("s.pos"));
  ASSERT_GE(pts.size(), rows.size() - 1);  // RTKLIB dates GGA by the RMC before it
  const gss::gnss::Geodetic g = gss::gnss::ecefToGeodetic(rows.back());
  EXPECT_NEAR(pts.back().y(), g.lat_rad * gss::gnss::kRadToDeg, 2e-9);
  EXPECT_NEAR(pts.back().x(), g.lon_rad * gss::gnss::kRadToDeg, 2e-9);
}

TEST_F(OutputsCli, RawlogEditSeesOneGpsObservationPerEpoch) {
  GSS_REQUIRE_TOOL("rawlog-edit", "mrpt-apps");
  const Result r = run("rawlog-edit --info -i " + file("s.rawlog"));
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("Overall number of objects         : 302"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("GNSS_SOLUTION /    301"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Earliest timestamp                : 17192171"), std::string::npos) << "UTC of 2024-06-24 08:19:42";
  // MRPT's own GGA reader makes a KML of it (next to the rawlog: a copy, not to replace our s.kml).
  fs::create_directories(file("mrpt"));
  fs::copy_file(file("s.rawlog"), file("mrpt/s.rawlog"), fs::copy_options::overwrite_existing);
  const Result k = run("rawlog-edit --export-gps-kml -i " + file("mrpt/s.rawlog"));
  ASSERT_EQ(k.exitCode, 0) << k.out;
  const std::string kml = readAll(file("mrpt/s.kml"));
  const gss::gnss::Geodetic g = gss::gnss::ecefToGeodetic(posRows(file("s.pos")).front());
  const std::size_t c = kml.find("<coordinates>");
  ASSERT_NE(c, std::string::npos) << kml;
  double lon = 0, lat = 0;
  ASSERT_EQ(std::sscanf(kml.c_str() + c + 13, " %lf,%lf", &lon, &lat), 2);
  EXPECT_NEAR(lon, g.lon_rad * gss::gnss::kRadToDeg, 1e-9) << "first epoch of MRPT's KML";
  EXPECT_NEAR(lat, g.lat_rad * gss::gnss::kRadToDeg, 1e-9);
}

TEST_F(OutputsCli, EvalAgainstOurNmeaIsExactAndLlhPosScoresLikeXyz) {
  Result r = run(gss::test::gssrtkExe() + " eval --json --sol " + file("s.pos") + " --truth " + file("s.nmea"));
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(r.out.find("\"truth_kind\": \"nmea\""), std::string::npos) << r.out;
  EXPECT_EQ(jsonNumber(r.out, {"evaluated_epochs"}), 301);
  EXPECT_LT(jsonNumber(r.out, {"all", "spatial", "max_m"}), 0.001);  // 7 decimals of minutes, 0.1 mm heights
  const Result xyz = run(gss::test::gssrtkExe() + " eval --json --sol " + file("s.pos") + " --truth " + data_.truth);
  const Result llh = run(gss::test::gssrtkExe() + " eval --json --sol " + file("s.llh.pos") + " --truth " + data_.truth);
  ASSERT_EQ(xyz.exitCode, 0);
  ASSERT_EQ(llh.exitCode, 0);
  for (const char* cls : {"horizontal", "vertical"})
    EXPECT_NEAR(jsonNumber(llh.out, {"all", cls, "rms_m"}), jsonNumber(xyz.out, {"all", cls, "rms_m"}), 2e-4) << cls;
  EXPECT_EQ(jsonNumber(llh.out, {"fix_rate_pct"}), jsonNumber(xyz.out, {"fix_rate_pct"}));
}

TEST_F(OutputsCli, OriginFormatOverrideAndUsageErrors) {
  const fs::path d = workDir("usage");
  const std::string common = gss::test::gssrtkExe() + " solve --mode spp --rover " + data_.rover + " --nav " + data_.nav;
  // --format applies to the --out after it; --origin is written in the CSV header.
  Result r = run(common + " --origin 35.1,136.9,50 --format llh --out " + (d / "spp.txt").string() + " --out " +
                 (d / "spp.csv").string());
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(readAll((d / "spp.txt").string()).find("latitude(deg) longitude(deg)"), std::string::npos);
  EXPECT_NE(readAll((d / "spp.csv").string()).find("lat_deg=35.100000000 lon_deg=136.900000000 height_m=50.0000"),
            std::string::npos);
  // No base, no --origin: the first solution is the origin.
  r = run(common + " --out " + (d / "first.tum").string());
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_NE(readAll((d / "first.tum").string()).find("(first solution)"), std::string::npos);

  EXPECT_EQ(run(common + " --out " + (d / "x.txt").string()).exitCode, 2) << "format unknown from the name";
  EXPECT_EQ(run(common + " --out " + (d / "y.pos").string() + " --format llh").exitCode, 2) << "--format without --out";
  EXPECT_EQ(run(common + " --format gpx --out " + (d / "z.gpx").string()).exitCode, 2);
  EXPECT_EQ(run(common + " --out " + (d / "a.pos").string() + " --out " + (d / "a.pos").string()).exitCode, 2);
  EXPECT_EQ(run(common + " --origin 95,0,0 --out " + (d / "b.pos").string()).exitCode, 2);
  for (const char* n : {"x.txt", "y.pos", "z.gpx", "a.pos", "b.pos"}) EXPECT_FALSE(fs::exists(d / n)) << n;
}

TEST_F(OutputsCli, AFailingOutputLeavesNoOtherOutput) {
  const fs::path d = workDir("failing");
  const Result r = run(gss::test::gssrtkExe() + " solve --mode spp --rover " + data_.rover + " --nav " + data_.nav +
                       " --out " + (d / "ok.pos").string() + " --out " + (d / "ok.kml").string() +
                       " --out /nonexistent-gss-dir/bad.csv");
  EXPECT_EQ(r.exitCode, 3) << r.out;
  EXPECT_NE(r.out.find("/nonexistent-gss-dir/bad.csv"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(d)) << "no output and no temporary file";
}
