// Every shipped settings file (config/default.ini, config/presets/*.ini) loads without an unknown or
// unused key, and a preset's keys reach the solver (its solution differs from the defaults').
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_paths.h"
#include "test_process.h"

namespace {

using gss::test::runCommand;
using gss::test::shellQuote;

TEST(ConfigPresets, LoadCleanlyAndTakeEffect) {
  GSS_REQUIRE_DATASET(rover, "static-3km-geonet-2005/07590920.05o");
  GSS_REQUIRE_DATASET(base, "static-3km-geonet-2005/30400920.05o");
  GSS_REQUIRE_DATASET(nav, "static-3km-geonet-2005/07590920.05n");
  gss::test::ScratchDir dir("gss_presets");
  const std::string cmd = gss::test::gssrtkExe() + " solve --mode fbkf --rover " + shellQuote(rover) + " --base " +
                          shellQuote(base) + " --nav " + shellQuote(nav) +
                          " --base-pos -3978242.4348,3382841.1715,3649902.7667";
  const auto plain = runCommand(cmd + " --out " + shellQuote(dir.file("plain.pos")));
  ASSERT_EQ(plain.exitCode, 0) << plain.output;
  std::vector<std::string> files = {gss::test::sourceDir() + "/config/default.ini"};
  for (const auto& e : std::filesystem::directory_iterator(gss::test::sourceDir() + "/config/presets"))
    if (e.path().extension() == ".ini") files.push_back(e.path().string());
  ASSERT_GE(files.size(), 3u);
  for (const std::string& f : files) {
    const std::string out = dir.file(std::filesystem::path(f).stem().string() + ".pos");
    const auto r = runCommand(cmd + " --config " + shellQuote(f) + " --out " + shellQuote(out));
    ASSERT_EQ(r.exitCode, 0) << f << "\n" << r.output;
    EXPECT_EQ(r.output.find("not used"), std::string::npos) << f << "\n" << r.output;
    EXPECT_EQ(r.output.find("unknown"), std::string::npos) << f << "\n" << r.output;
  }
  // The [spp] section states the SPP defaults too.
  const std::string spp = gss::test::gssrtkExe() + " solve --mode spp --rover " + shellQuote(rover) + " --nav " + shellQuote(nav);
  ASSERT_EQ(runCommand(spp + " --out " + shellQuote(dir.file("spp_plain.pos"))).exitCode, 0);
  const auto sppIni = runCommand(spp + " --config " + shellQuote(files[0]) + " --out " + shellQuote(dir.file("spp_ini.pos")));
  ASSERT_EQ(sppIni.exitCode, 0) << sppIni.output;
  EXPECT_EQ(sppIni.output.find("not used"), std::string::npos) << sppIni.output;
  EXPECT_EQ(gss::test::readFile(dir.file("spp_plain.pos")).substr(600), gss::test::readFile(dir.file("spp_ini.pos")).substr(600));
  // default.ini states the defaults; low-cost changes the phase weights, so its sigmas differ.
  EXPECT_EQ(gss::test::readFile(dir.file("plain.pos")).substr(400), gss::test::readFile(dir.file("default.pos")).substr(400));
  EXPECT_NE(gss::test::readFile(dir.file("plain.pos")).substr(400), gss::test::readFile(dir.file("low-cost.pos")).substr(400));
}

}  // namespace
