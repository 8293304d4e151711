// `gssrtk solve --config FILE.conf`: an RTKLIB options file gives the same solution as the equivalent
// gssrtk flags, lists the keys it did not carry over, and reports bad values at their file:line.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "test_paths.h"
#include "test_process.h"

namespace {

using gss::test::runCommand;
using gss::test::shellQuote;

/** The solution lines of a .pos file (header lines start with '%'). */
std::vector<std::string> solutionLines(const std::string& path) {
  std::istringstream in(gss::test::readFile(path));
  std::vector<std::string> rows;
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && l[0] != '%') rows.push_back(l);
  return rows;
}

class RtklibConf : public ::testing::Test {
 protected:
  gss::test::ScratchDir dir{"gss_rtklib_conf"};
  std::string exe = gss::test::gssrtkExe();
};

// GEONET 2005 station 3040 as base: its ECEF position from the RINEX header, written as RTKLIB's
// ant2-pos1..3 in the xyz flavour.
constexpr const char* kGeonetBase = "-3978242.4348,3382841.1715,3649902.7667";

TEST_F(RtklibConf, SameSolutionAsTheEquivalentFlags) {
  GSS_REQUIRE_DATASET(rover, "static-3km-geonet-2005/07590920.05o");
  GSS_REQUIRE_DATASET(base, "static-3km-geonet-2005/30400920.05o");
  GSS_REQUIRE_DATASET(nav, "static-3km-geonet-2005/07590920.05n");
  const std::string conf = dir.file("kine.conf");
  gss::test::writeFile(conf,
                       "# rtkpost options\n"
                       "pos1-posmode       =kinematic  # (0:single,1:dgps,2:kinematic,3:static,...)\n"
                       "pos1-frequency     =l1+l2      # (1:l1,2:l1+l2,3:l1+l2+l5)\n"
                       "pos1-soltype       =2          # (0:forward,1:backward,2:combined)\n"
                       "pos1-elmask        =20         # (deg)\n"
                       "pos1-navsys        =1          # (1:gps+2:sbas+4:glo+8:gal+16:qzs+32:comp)\n"
                       "pos2-armode        =continuous\n"
                       "pos2-arthres       =2.5\n"
                       "pos2-niter         =1          # no counterpart\n"
                       "ant2-postype       =xyz\n"
                       "ant2-pos1          =-3978242.4348\n"
                       "ant2-pos2          =3382841.1715\n"
                       "ant2-pos3          =3649902.7667\n"
                       "out-solformat      =xyz\n");
  const std::string inputs = " --rover " + shellQuote(rover) + " --base " + shellQuote(base) + " --nav " + shellQuote(nav);
  const auto viaConf = runCommand(exe + " solve" + inputs + " --config " + shellQuote(conf) + " --out " +
                                  shellQuote(dir.file("conf.pos")));
  ASSERT_EQ(viaConf.exitCode, 0) << viaConf.output;
  const auto viaFlags = runCommand(exe + " solve --mode fbkf" + inputs + " --systems G --freqs 2 --elmask 20 " +
                                   "--armode continuous --ratio 2.5 --base-pos " + kGeonetBase + " --out " +
                                   shellQuote(dir.file("flags.pos")));
  ASSERT_EQ(viaFlags.exitCode, 0) << viaFlags.output;
  const auto a = solutionLines(dir.file("conf.pos")), b = solutionLines(dir.file("flags.pos"));
  ASSERT_GT(a.size(), 100u);
  EXPECT_EQ(a, b);
  // The one key without a counterpart is named with its line; translated keys are not.
  EXPECT_NE(viaConf.output.find("pos2-niter=1 (line 9)"), std::string::npos) << viaConf.output;
  EXPECT_EQ(viaConf.output.find("pos1-elmask=20 (line"), std::string::npos) << viaConf.output;
  // A different elevation mask through the file changes the solution (the keys are not ignored).
  const auto defaultMask = runCommand(exe + " solve --mode fbkf" + inputs + " --systems G --freqs 2 " +
                                      "--armode continuous --ratio 2.5 --base-pos " + kGeonetBase + " --out " +
                                      shellQuote(dir.file("mask15.pos")));
  ASSERT_EQ(defaultMask.exitCode, 0) << defaultMask.output;
  EXPECT_NE(solutionLines(dir.file("mask15.pos")), a);
}

TEST_F(RtklibConf, SinglePointModeAndExcludedSatellites) {
  GSS_REQUIRE_DATASET(rover, "static-3km-geonet-2005/07590920.05o");
  GSS_REQUIRE_DATASET(nav, "static-3km-geonet-2005/07590920.05n");
  const std::string conf = dir.file("spp.conf");
  gss::test::writeFile(conf, "pos1-posmode =single\npos1-exclsats =G07 G24 +G01\npos1-elmask =10\n");
  // Solutions without a redundant satellite are kept (as RTKLIB does) so that every run has the
  // same epochs whatever the satellites excluded.
  const std::string inputs = " --rover " + shellQuote(rover) + " --nav " + shellQuote(nav) + " --set spp.min_redundancy=0";
  const auto viaConf = runCommand(exe + " solve" + inputs + " --config " + shellQuote(conf) + " --out " +
                                  shellQuote(dir.file("conf.pos")));
  ASSERT_EQ(viaConf.exitCode, 0) << viaConf.output;
  EXPECT_NE(viaConf.output.find("+G01"), std::string::npos) << "forced inclusion must be reported as ignored";
  const auto viaSet = runCommand(exe + " solve --mode spp" + inputs + " --set spp.exclude=G07,G24 --elmask 10 --out " +
                                 shellQuote(dir.file("set.pos")));
  ASSERT_EQ(viaSet.exitCode, 0) << viaSet.output;
  const auto all = runCommand(exe + " solve --mode spp" + inputs + " --elmask 10 --out " + shellQuote(dir.file("all.pos")));
  ASSERT_EQ(all.exitCode, 0) << all.output;
  const auto a = solutionLines(dir.file("conf.pos"));
  ASSERT_GT(a.size(), 100u);
  EXPECT_EQ(a, solutionLines(dir.file("set.pos")));
  // Excluding two satellites lowers the satellite count (column ns, the 7th) of some epochs.
  const auto full = solutionLines(dir.file("all.pos"));
  ASSERT_EQ(full.size(), a.size());
  auto ns = [](const std::string& row) {
    std::istringstream f(row);
    std::string t;
    for (int i = 0; i < 7; ++i) f >> t;
    return std::stoi(t);
  };
  int fewer = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE(ns(a[i]), ns(full[i]));
    fewer += ns(a[i]) < ns(full[i]);
  }
  EXPECT_GT(fewer, 50);
}

TEST_F(RtklibConf, LlhSolutionFormatAppliesToPosOutputs) {
  GSS_REQUIRE_DATASET(rover, "static-3km-geonet-2005/07590920.05o");
  GSS_REQUIRE_DATASET(nav, "static-3km-geonet-2005/07590920.05n");
  const std::string conf = dir.file("llh.conf");
  gss::test::writeFile(conf, "pos1-posmode =single\nout-solformat =llh\n");
  const std::string inputs = " --rover " + shellQuote(rover) + " --nav " + shellQuote(nav);
  const auto viaConf = runCommand(exe + " solve" + inputs + " --config " + shellQuote(conf) + " --out " +
                                  shellQuote(dir.file("conf.pos")) + " --format xyz --out " + shellQuote(dir.file("xyz.pos")));
  ASSERT_EQ(viaConf.exitCode, 0) << viaConf.output;
  const auto viaFlag = runCommand(exe + " solve --mode spp" + inputs + " --format llh --out " + shellQuote(dir.file("flag.pos")));
  ASSERT_EQ(viaFlag.exitCode, 0) << viaFlag.output;
  EXPECT_EQ(solutionLines(dir.file("conf.pos")), solutionLines(dir.file("flag.pos")));
  // An explicit --format wins over the file's out-solformat.
  EXPECT_NE(solutionLines(dir.file("xyz.pos")), solutionLines(dir.file("flag.pos")));
}

TEST_F(RtklibConf, BadValuesNameTheFileAndLine) {
  GSS_REQUIRE_DATASET(rover, "static-3km-geonet-2005/07590920.05o");
  GSS_REQUIRE_DATASET(nav, "static-3km-geonet-2005/07590920.05n");
  const std::string inputs = " --rover " + shellQuote(rover) + " --nav " + shellQuote(nav);
  const struct {
    const char* text;
    const char* expected;
  } cases[] = {
      {"pos1-posmode =single\npos1-elmask =high\n", "bad.conf:2: pos1-elmask = 'high': expected a number"},
      {"pos1-posmode =ppp-kine\n", "bad.conf:1: pos1-posmode = 'ppp-kine': gssrtk processes single, kinematic and static"},
      {"pos1-posmode =single\npos1-exclsats =G05 Q99\n", "bad.conf:2: pos1-exclsats"},
      {"pos1-posmode =single\nthis line has no equals sign\n", "bad.conf:2: expected 'key =value'"},
      {"pos1-posmode =kinematic\npos2-armode =sometimes\n", "bad.conf:2: pos2-armode = 'sometimes': expected one of"},
  };
  for (const auto& c : cases) {
    const std::string conf = dir.file("bad.conf"), out = dir.file("bad.pos");
    gss::test::writeFile(conf, c.text);
    const auto r = runCommand(exe + " solve" + inputs + " --config " + shellQuote(conf) + " --out " + shellQuote(out));
    EXPECT_EQ(r.exitCode, 3) << c.text << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << "expected '" << c.expected << "' in:\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.text;
  }
}

}  // namespace
