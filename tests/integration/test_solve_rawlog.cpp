// `gssrtk solve --rawlog`: a rawlog made by `gssrtk convert` from RINEX files must give the same
// solutions as those RINEX files, byte for byte, for every shared dataset pair and for SPP and
// the RTK filter (fbkf); and bad rawlogs must end with exit code 3 and "file: problem". Runs the
// built CLI as a subprocess (it loads libgss_obs.so at run time, so this also checks that the
// plugin's gss::gnss::InputError is caught by the CLI across the dlopen boundary).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_paths.h"
#include "test_process.h"

namespace {

namespace fs = std::filesystem;

using Result = gss::test::CommandResult;

std::string quote(const std::string& s) { return gss::test::shellQuote(s); }

Result run(const std::string& command) { return gss::test::runCommand(command); }

std::string data(const std::string& rel) { return gss::test::datasetPath(rel); }

/** "X,Y,Z" from a file holding "X Y Z". */
std::string xyzArg(const std::string& path) {
  std::ifstream in(path);
  double x = 0, y = 0, z = 0;
  in >> x >> y >> z;
  EXPECT_TRUE(bool(in)) << path;
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.4f,%.4f,%.4f", x, y, z);
  return buf;
}

/** A .pos file split into its '%' header lines and its solution rows. */
struct PosFile {
  std::vector<std::string> header, rows;
};

PosFile readPos(const std::string& path) {
  PosFile p;
  std::ifstream in(path);
  EXPECT_TRUE(bool(in)) << "cannot read " << path;
  for (std::string line; std::getline(in, line);) (line.rfind("%", 0) == 0 ? p.header : p.rows).push_back(line);
  return p;
}

bool namesInputFile(const std::string& line) { return line.rfind("% inp file", 0) == 0; }

std::vector<std::string> withoutInputFiles(const std::vector<std::string>& header) {
  std::vector<std::string> h;
  for (const auto& l : header)
    if (!namesInputFile(l)) h.push_back(l);
  return h;
}

struct DatasetPair {
  std::string name, rover, base;
  std::vector<std::string> nav;
  std::string basePos;  ///< --base-pos value; empty: the base header's APPROX POSITION (from the rawlog's header object)
};

class SolveRawlog : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("gss_solve_rawlog_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string file(const std::string& name) const { return (dir / name).string(); }

  static std::string navArgs(const std::vector<std::string>& nav) {
    std::string s;
    for (const auto& n : nav) s += " --nav " + quote(n);
    return s;
  }

  std::string convert(const DatasetPair& d, bool withBase = true, bool withNav = true) {
    const std::string out = file(d.name + (withBase ? "" : "-rover") + (withNav ? "" : "-nonav") + ".rawlog");
    const Result r = run(quote(gss::test::gssrtkExe()) + " convert --rover " + quote(d.rover) +
                         (withBase ? " --base " + quote(d.base) : "") + (withNav ? navArgs(d.nav) : "") + " --out " +
                         quote(out));
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return out;
  }

  /** solve from RINEX and from `rawlog` (+ `rawlogNav`); both .pos files must agree byte for byte
   *  except for the lines that name the input files. */
  void expectSameSolutions(const DatasetPair& d, const std::string& mode, const std::string& rawlog,
                           const std::vector<std::string>& rawlogNav = {}) {
    SCOPED_TRACE(d.name + " --mode " + mode);
    const std::string common =
        " solve --mode " + mode + (d.basePos.empty() ? "" : " --base-pos " + d.basePos);
    const std::string fromRinex = file(d.name + "-" + mode + "-rinex.pos"), fromRawlog = file(d.name + "-" + mode + "-rawlog.pos");
    Result r = run(quote(gss::test::gssrtkExe()) + common + " --rover " + quote(d.rover) + " --base " + quote(d.base) +
                   navArgs(d.nav) + " --out " + quote(fromRinex));
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = run(quote(gss::test::gssrtkExe()) + common + " --rawlog " + quote(rawlog) + navArgs(rawlogNav) + " --out " +
            quote(fromRawlog));
    ASSERT_EQ(r.exitCode, 0) << r.output;

    const PosFile a = readPos(fromRinex), b = readPos(fromRawlog);
    ASSERT_GT(a.rows.size(), 10u);
    ASSERT_EQ(a.rows.size(), b.rows.size());
    for (std::size_t i = 0; i < a.rows.size(); ++i) ASSERT_EQ(a.rows[i], b.rows[i]) << "row " << i;
    EXPECT_EQ(withoutInputFiles(a.header), withoutInputFiles(b.header));
    // The rawlog run names the rawlog, then its extra --nav files.
    std::vector<std::string> inputs;
    for (const auto& l : b.header)
      if (namesInputFile(l)) inputs.push_back(l.substr(l.find(':') + 2));
    std::vector<std::string> expected = {rawlog};
    expected.insert(expected.end(), rawlogNav.begin(), rawlogNav.end());
    EXPECT_EQ(inputs, expected);
  }

  void checkPair(const DatasetPair& d) {
    const std::string rawlog = convert(d);
    expectSameSolutions(d, "spp", rawlog);
    expectSameSolutions(d, "fbkf", rawlog);
  }
};

DatasetPair nagoya() {
  const std::string p = "static-1m-nagoya-2024/";
  return {"nagoya", data(p + "rover.obs"), data(p + "base.obs"), {data(p + "base.nav")}, xyzArg(data(p + "base.xyz"))};
}

TEST_F(SolveRawlog, StaticNagoya) {
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  checkPair(nagoya());
}

TEST_F(SolveRawlog, StaticFujisawa) {
  GSS_REQUIRE_DATASET(rover, "static-5km-fujisawa-2021/SEPT078M1.21O");
  const std::string p = "static-5km-fujisawa-2021/";
  checkPair({"fujisawa-static", rover, data(p + "3034078M1.21O"), {data(p + "SEPT078M.21P")}, xyzArg(data(p + "base.xyz"))});
}

TEST_F(SolveRawlog, KinematicFujisawa) {
  GSS_REQUIRE_DATASET(rover, "kinematic-5km-fujisawa-2021/SEPT265G.21O");
  const std::string p = "kinematic-5km-fujisawa-2021/";
  checkPair({"fujisawa-kinematic", rover, data(p + "3034265G.21O"), {data(p + "SEPT2650.21P")}, xyzArg(data(p + "base.xyz"))});
}

TEST_F(SolveRawlog, StaticGeonet2005BasePositionFromTheRawlogHeader) {
  GSS_REQUIRE_DATASET(rover, "static-3km-geonet-2005/07590920.05o");
  const std::string p = "static-3km-geonet-2005/";
  checkPair({"geonet-2005", rover, data(p + "30400920.05o"), {data(p + "07590920.05n")}, ""});
}

TEST_F(SolveRawlog, SpirentDynamic) {
  GSS_REQUIRE_DATASET(rover, "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs");
  const std::string p = "sim-spirent-stuttgart-2023/";
  checkPair({"spirent-dynamic", rover, data(p + "Base-static_MO_Spirent.obs"),
             {data(p + "RINEX_GN_Spirent.23N"), data(p + "RINEX_EN_Spirent.23L")}, xyzArg(data(p + "base.xyz"))});
}

// A rawlog without navigation data needs --nav, and then gives the same solutions as RINEX.
TEST_F(SolveRawlog, ExtraNavFilesAreAddedToTheRawlogs) {
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  const DatasetPair d = nagoya();
  const std::string rawlog = convert(d, true, false);
  const Result r = run(quote(gss::test::gssrtkExe()) + " solve --mode spp --rawlog " + quote(rawlog) + " --out " +
                       quote(file("nonav.pos")));
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_NE(r.output.find(rawlog + ": no usable broadcast ephemeris"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(file("nonav.pos")));
  expectSameSolutions(d, "spp", rawlog, d.nav);
}

TEST_F(SolveRawlog, RawlogWithoutBaseStationFailsForRtkButServesSpp) {
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  const DatasetPair d = nagoya();
  const std::string rawlog = convert(d, false);
  const std::string out = file("nobase.pos");
  Result r = run(quote(gss::test::gssrtkExe()) + " solve --mode fbkf --rawlog " + quote(rawlog) + " --base-pos " +
                 d.basePos + " --out " + quote(out));
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_NE(r.output.find("gssrtk solve: " + rawlog + ": no BASE station in this rawlog"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  r = run(quote(gss::test::gssrtkExe()) + " solve --mode spp --rawlog " + quote(rawlog) + " --out " + quote(out));
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_GT(readPos(out).rows.size(), 10u);
}

TEST_F(SolveRawlog, TruncatedOrInvalidRawlogIsAnInputError) {
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  const DatasetPair d = nagoya();
  const std::string rawlog = convert(d);
  std::string bytes;
  {
    std::ifstream in(rawlog, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    bytes = ss.str();
  }
  ASSERT_GT(bytes.size(), 1000u);
  // Cut in the middle of the epochs (the error comes while solving), near the start (inside the
  // header objects: the error comes at open), and a file that is not a rawlog at all.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"half.rawlog", bytes.substr(0, bytes.size() / 2)},
      {"head.rawlog", bytes.substr(0, 100)},
      {"text.rawlog", "this is not a rawlog\n"}};
  for (const auto& [name, content] : cases) {
    for (const char* mode : {"spp", "fbkf"}) {
      SCOPED_TRACE(name + " " + mode);
      const std::string path = file(name), out = file(name + ".pos");
      std::ofstream(path, std::ios::binary) << content;
      const Result r = run(quote(gss::test::gssrtkExe()) + " solve --mode " + mode + " --rawlog " + quote(path) +
                           " --base-pos " + d.basePos + " --out " + quote(out));
      EXPECT_EQ(r.exitCode, 3) << r.output;
      EXPECT_EQ(r.output.rfind("gssrtk solve: " + path + ": ", 0), 0u) << r.output;  // "file: problem" first
      EXPECT_FALSE(fs::exists(out));
    }
  }
  const Result r = run(quote(gss::test::gssrtkExe()) + " solve --rawlog " + quote(file("missing.rawlog")) + " --out " +
                       quote(file("m.pos")));
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_NE(r.output.find(file("missing.rawlog") + ": cannot open"), std::string::npos) << r.output;
}

TEST_F(SolveRawlog, RoverOrBaseWithRawlogIsAUsageError) {
  const std::string exe = quote(gss::test::gssrtkExe());
  for (const char* extra : {" --rover r.obs", " --base b.obs"}) {
    SCOPED_TRACE(extra);
    const Result r = run(exe + " solve --rawlog x.rawlog" + extra + " --out " + quote(file("u.pos")));
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find("--rawlog"), std::string::npos) << r.output;
  }
  // Neither --rover nor --rawlog.
  EXPECT_EQ(run(exe + " solve --nav n.nav --out " + quote(file("u.pos"))).exitCode, 2);
  const Result help = run(exe + " solve --help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("--rawlog"), std::string::npos);
}

}  // namespace
