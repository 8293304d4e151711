// gssrtk convert end to end: RINEX -> rawlog -> rawlog-edit / RawLogViewer (our plugin), rawlog ->
// RINEX, RINEX <-> compact RINEX, and the exit codes of bad input. Runs the built tools as
// subprocesses; the epoch counts come from our RINEX reader.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include "gss/gnss/rinex_obs.h"
#include "test_paths.h"
#include "test_process.h"

namespace {

using gss::test::binaryDir;
using gss::test::gssrtkExe;

using Result = gss::test::CommandResult;

Result run(const std::string& command) { return gss::test::runCommand(command); }

std::size_t countEpochs(const std::string& path) {
  gss::gnss::RinexObsReader r(path);
  gss::gnss::ObservationEpoch e;
  std::size_t n = 0;
  while (r.next(e)) ++n;
  return n;
}

class RawlogCli : public ::testing::Test {
 protected:
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gss_rawlog_cli_" + std::to_string(::getpid()));
  std::string plugin = binaryDir() + "/libgss_obs.so";
  void SetUp() override { std::filesystem::create_directories(dir); }
  void TearDown() override { std::filesystem::remove_all(dir); }
  std::string file(const std::string& name) const { return (dir / name).string(); }
};

TEST_F(RawlogCli, RinexToRawlogSeenByRawlogEditAndBackToRinex) {
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  GSS_REQUIRE_DATASET(base, "static-1m-nagoya-2024/base.obs");
  GSS_REQUIRE_DATASET(nav, "static-1m-nagoya-2024/base.nav");
  const std::string out = file("nagoya.rawlog");
  auto r = run(gssrtkExe() + " convert --rover " + rover + " --base " + base + " --nav " + nav + " --out " + out);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  ASSERT_TRUE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".tmp"));
  const std::size_t roverEpochs = countEpochs(rover), baseEpochs = countEpochs(base);
  // 2 header objects + 1 navigation object + every epoch.
  const std::size_t objects = 3 + roverEpochs + baseEpochs;

  r = run("rawlog-edit -p " + plugin + " --info -i " + out);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("Overall number of objects\\s*:\\s*(\\d+)"))) << r.output;
  EXPECT_EQ(std::stoul(m[1]), objects) << r.output;
  // Without the plugin rawlog-edit cannot read our objects (and says so, though it exits 0).
  r = run("rawlog-edit --info -i " + out);
  EXPECT_EQ(r.output.find("Overall number of objects         : " + std::to_string(objects)), std::string::npos);

  const std::string back = file("back");
  r = run(gssrtkExe() + " convert --rawlog " + out + " --to rinex --out-dir " + back);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(countEpochs(back + "/rover.obs"), roverEpochs);
  EXPECT_EQ(countEpochs(back + "/base.obs"), baseEpochs);
}

TEST_F(RawlogCli, CompactRinexRoundTrip) {
  GSS_REQUIRE_DATASET(rover, "static-5km-fujisawa-2021/SEPT078M1.21O");
  const std::string crx = file("rover.crx"), obs = file("rover.obs");
  auto r = run(gssrtkExe() + " convert --to crx --in " + rover + " --out " + crx);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run(gssrtkExe() + " convert --to rinex --in " + crx + " --out " + obs);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_LT(std::filesystem::file_size(crx), std::filesystem::file_size(rover));
  EXPECT_EQ(countEpochs(obs), countEpochs(rover));
  EXPECT_EQ(countEpochs(crx), countEpochs(rover));
}

TEST_F(RawlogCli, ExitCodes) {
  auto r = run(gssrtkExe() + " convert --rover x.obs");  // no --out
  EXPECT_EQ(r.exitCode, 2) << r.output;
  r = run(gssrtkExe() + " convert --bogus 1");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  r = run(gssrtkExe() + " convert");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  r = run(gssrtkExe() + " convert --help");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  const std::string missing = file("missing.obs");
  r = run(gssrtkExe() + " convert --rover " + missing + " --out " + file("x.rawlog"));
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_NE(r.output.find(missing), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(file("x.rawlog")));
  // A rawlog cut in the middle: exit 3 and the number of objects read.
  GSS_REQUIRE_DATASET(rover, "static-5km-fujisawa-2021/SEPT078M1.21O");
  const std::string good = file("good.rawlog"), cut = file("cut.rawlog");
  ASSERT_EQ(run(gssrtkExe() + " convert --rover " + rover + " --out " + good).exitCode, 0);
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  r = run(gssrtkExe() + " convert --rawlog " + cut + " --to rinex --out-dir " + file("cutdir"));
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_NE(r.output.find(cut + ": "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("truncated file"), std::string::npos) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("\\d+ (complete )?objects"))) << r.output;
  EXPECT_FALSE(std::filesystem::exists(file("cutdir/rover.obs"))) << "no half-written output";
}

// RawLogViewer loads a converted file with our plugin under a virtual display. Xvfb has no window
// manager, so rawlog_x11_tool.c (built here with cc) enlarges the window and clicks the first
// rover epoch, whose description (our getDescriptionAsText table) then fills the right pane; the
// screenshot of doc/img/rawlogviewer.png was taken this way (GSS_RAWLOGVIEWER_SHOT=path keeps it).
TEST_F(RawlogCli, RawLogViewerLoadsOurRawlog) {
  if (std::system("command -v RawLogViewer >/dev/null && command -v xvfb-run >/dev/null && command -v import >/dev/null"))
    GTEST_SKIP() << "RawLogViewer, xvfb-run or imagemagick's import not installed";
  GSS_REQUIRE_DATASET(rover, "static-1m-nagoya-2024/rover.obs");
  GSS_REQUIRE_DATASET(base, "static-1m-nagoya-2024/base.obs");
  GSS_REQUIRE_DATASET(nav, "static-1m-nagoya-2024/base.nav");
  const std::string out = file("view.rawlog"), shot = file("shot.png"), tool = file("x11tool");
  ASSERT_EQ(run(gssrtkExe() + " convert --rover " + rover + " --base " + base + " --nav " + nav + " --out " + out).exitCode, 0);
  const bool haveTool = run("cc " + gss::test::sourceDir() + "/tests/integration/rawlog_x11_tool.c -o " + tool +
                            " -lX11 -l:libXtst.so.6").exitCode == 0;
  // A private HOME whose RawLogViewer config turns the start-up tips dialog off.
  std::filesystem::create_directories(dir / "home/.RawLogViewer");
  std::ofstream((dir / "home/.RawLogViewer/config.cfg").string()) << "[tips]\nshow=0\n";
  const std::string arrange = haveTool ? tool + " resize 1280 900; sleep 2; " + tool + " click 200 173; sleep 2; " : "";
  const std::string script = "RawLogViewer -l " + plugin + " " + out + " & pid=$!; sleep 8; " + arrange +
                             "import -window root " + shot + "; kill -0 $pid && alive=1; kill $pid; wait $pid; test \"$alive\" = 1";
  const auto r = run("HOME=" + (dir / "home").string() + " timeout 120 xvfb-run -a -s '-screen 0 1280x900x24' sh -c '" +
                     script + "'");
  EXPECT_EQ(r.exitCode, 0) << "RawLogViewer died before the screenshot:\n" << r.output;
  ASSERT_TRUE(std::filesystem::exists(shot)) << r.output;
  EXPECT_GT(std::filesystem::file_size(shot), haveTool ? 100000u : 10000u) << "an empty screen";
  if (const char* keep = std::getenv("GSS_RAWLOGVIEWER_SHOT"))
    std::filesystem::copy_file(shot, keep, std::filesystem::copy_options::overwrite_existing);
}

}  // namespace
