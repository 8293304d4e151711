// RINEX navigation reader: every shared nav file against an independent scan of its text, header
// values against the text, RINEX 2 GLONASS and RINEX 4 built from real records, and bad input.
#include <gtest/gtest.h>

#include <cctype>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "gss/gnss/error.h"
#include "gss/gnss/orbit.h"
#include "gss/gnss/rinex_nav.h"
#include "test_paths.h"

using namespace gss::gnss;

namespace {

std::vector<std::string> readLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(l);
  }
  return lines;
}

/** Writes text to a fresh temporary file and removes it at scope end. */
class TempFile {
 public:
  explicit TempFile(const std::string& text) {
    static int counter = 0;
    path_ = (std::filesystem::temp_directory_path() /
             ("gss_nav_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".rnx"))
                .string();
    std::ofstream(path_) << text;
  }
  ~TempFile() { std::filesystem::remove(path_); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

/** Record-start lines per system letter, by a regular expression independent of the reader. */
std::map<char, int> countRecordsByGrep(const std::string& path, bool rinex2, char rinex2Letter) {
  std::map<char, int> n;
  const std::regex v3(R"(^[GRECJSI][0-9]{2} [0-9]{4} [0-9 ][0-9] [0-9 ][0-9] .*)");
  const std::regex v2(R"(^[ 0-9][0-9] [0-9 ][0-9] [ 0-9][0-9] [ 0-9][0-9] .*)");
  bool body = false;
  for (const auto& l : readLines(path)) {
    if (!body) {
      body = l.find("END OF HEADER") != std::string::npos;
      continue;
    }
    if (rinex2 ? std::regex_match(l, v2) : std::regex_match(l, v3)) ++n[rinex2 ? rinex2Letter : l[0]];
  }
  return n;
}

std::map<char, int> countParsed(const NavigationData& nav) {
  std::map<char, int> n;
  for (const auto& k : nav.kepler) ++n[systemLetter(k.sat.sys)];
  if (!nav.glonass.empty()) n['R'] = int(nav.glonass.size());
  return n;
}

const KeplerEphemeris* findKepler(const NavigationData& nav, const char* sat, const GpsTime& toc) {
  SatId id;
  SatId::parse(sat, id);
  for (const auto& k : nav.kepler)
    if (k.sat == id && k.toc == toc) return &k;
  return nullptr;
}

GpsTime gpst(int y, int mo, int d, int h, int mi, double s) { return GpsTime::fromCalendar({y, mo, d, h, mi, s}); }

void expectInputError(const std::string& text, std::size_t line, const std::string& fragment) {
  TempFile f(text);
  try {
    readRinexNav(f.path());
    ADD_FAILURE() << "no InputError, expected: " << fragment;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f.path());
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(e.problem().find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

struct NavFileCase {
  const char* path;
  bool rinex2;
};

class EveryNavFile : public ::testing::TestWithParam<NavFileCase> {};

TEST_P(EveryNavFile, RecordCountsMatchTheText) {
  GSS_REQUIRE_DATASET(path, GetParam().path);
  const NavigationData nav = readRinexNav(path);
  const auto expected = countRecordsByGrep(path, GetParam().rinex2, 'G');
  EXPECT_EQ(countParsed(nav), expected) << nav.warnings.summary();
  EXPECT_EQ(nav.warnings.total(), 0u) << nav.warnings.summary();
  EXPECT_GT(nav.leapSeconds, 0);
  for (const auto& k : nav.kepler) {
    EXPECT_LT(std::fabs(k.toe - k.toc), 4 * 3600.0) << k.sat.toString();  // week resolved right
    // (Nagoya's test satellites C56/C58, flagged unhealthy, carry toe two days after transmission.)
    if (k.health == 0) {
      EXPECT_LT(std::fabs(k.transmissionTime - k.toe), 6 * 3600.0) << k.sat.toString();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    SharedData, EveryNavFile,
    ::testing::Values(NavFileCase{"static-1m-nagoya-2024/base.nav", false},
                      NavFileCase{"static-5km-fujisawa-2021/SEPT078M.21P", false},
                      NavFileCase{"kinematic-5km-fujisawa-2021/SEPT2650.21P", false},
                      NavFileCase{"static-3km-geonet-2005/07590920.05n", true},
                      NavFileCase{"static-3km-geonet-2005/30400920.05n", true},
                      NavFileCase{"sim-spirent-stuttgart-2023/RINEX_GN_Spirent.23N", false},
                      NavFileCase{"sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L", false}),
    [](const ::testing::TestParamInfo<NavFileCase>& param) {  // readable ctest names: the file name
      std::string name = param.param.path;
      name = name.substr(name.find('/') + 1);
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return name;
    });

TEST(RinexNav, NagoyaHeaderValuesAsWritten) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const NavigationData nav = readRinexNav(path);
  EXPECT_EQ(nav.leapSeconds, 18);
  ASSERT_TRUE(nav.iono.hasGpsKlobuchar);
  EXPECT_DOUBLE_EQ(nav.iono.gpsAlpha[0], 1.8626e-08);
  EXPECT_DOUBLE_EQ(nav.iono.gpsAlpha[2], -1.1921e-07);
  EXPECT_DOUBLE_EQ(nav.iono.gpsBeta[3], -2.6214e+05);
  ASSERT_TRUE(nav.iono.hasGalileoNequick);
  EXPECT_DOUBLE_EQ(nav.iono.galileoAi[0], 1.6175e+02);
  EXPECT_DOUBLE_EQ(nav.iono.galileoAi[2], 1.9379e-02);
  EXPECT_FALSE(nav.iono.hasBeidouKlobuchar);
  ASSERT_EQ(nav.timeCorrections.size(), 3u);
  EXPECT_EQ(nav.timeCorrections[0].type, "GPUT");
  EXPECT_DOUBLE_EQ(nav.timeCorrections[0].a0_s, -9.3132257462e-10);
  EXPECT_DOUBLE_EQ(nav.timeCorrections[0].a1_sps, -7.993605777e-15);
  EXPECT_EQ(nav.timeCorrections[0].refWeek, 2320);
  EXPECT_DOUBLE_EQ(nav.timeCorrections[0].refTow_s, 319488);
  EXPECT_EQ(nav.timeCorrections[2].type, "GAGP");
}

TEST(RinexNav, Rinex3DExponentsWithoutLeadingDigitAndQzssIono) {
  GSS_REQUIRE_DATASET(path, "static-5km-fujisawa-2021/SEPT078M.21P");
  const NavigationData nav = readRinexNav(path);
  EXPECT_EQ(nav.leapSeconds, 18);
  ASSERT_TRUE(nav.iono.hasQzssKlobuchar);
  EXPECT_DOUBLE_EQ(nav.iono.qzsBeta[3], -.2163e+07);
  EXPECT_DOUBLE_EQ(nav.iono.galileoAi[1], .5859e-01);  // GAL line with three coefficients
  // E08 2021 03 19 10 40 00  .603088719072D-02 -.568434188608D-11 ...; data sources 516 -> I/NAV
  const KeplerEphemeris* e08 = findKepler(nav, "E08", gpst(2021, 3, 19, 10, 40, 0));
  ASSERT_NE(e08, nullptr);
  EXPECT_DOUBLE_EQ(e08->af0_s, .603088719072e-02);
  EXPECT_DOUBLE_EQ(e08->af1_sps, -.568434188608e-11);
  EXPECT_DOUBLE_EQ(e08->crs_m, -.385e+02);
  EXPECT_EQ(e08->dataSources, 516);
  EXPECT_EQ(e08->message, NavMessage::INAV);
  EXPECT_DOUBLE_EQ(e08->accuracy_m, 3.12);
  EXPECT_DOUBLE_EQ(e08->tgd_s[0], -.395812094212e-08);
  EXPECT_DOUBLE_EQ(e08->tgd_s[1], -.442378222942e-08);
  // toe 470400 s of GAL week 2149 = Friday 10:40
  EXPECT_EQ(e08->toe, gpst(2021, 3, 19, 10, 40, 0));
}

TEST(RinexNav, NagoyaRecordsPerSystemTimeConversions) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const NavigationData nav = readRinexNav(path);
  // GPS G05: toc 10:00, toe 122400 s (Mon 10:00), transmitted at 115218 s (Mon 08:00:18), fit 4 h,
  // "-9.821875000000E+01" glued to the previous field.
  const KeplerEphemeris* g05 = findKepler(nav, "G05", gpst(2024, 6, 24, 10, 0, 0));
  ASSERT_NE(g05, nullptr);
  EXPECT_EQ(g05->toe, gpst(2024, 6, 24, 10, 0, 0));
  EXPECT_EQ(g05->transmissionTime, gpst(2024, 6, 24, 8, 0, 18));
  EXPECT_DOUBLE_EQ(g05->crs_m, -98.21875);
  EXPECT_DOUBLE_EQ(g05->sqrtA_sqrtm, 5.153635631561e+03);
  EXPECT_DOUBLE_EQ(g05->tgd_s[0], -1.071020960808e-08);
  EXPECT_DOUBLE_EQ(g05->iodc, 72);
  EXPECT_DOUBLE_EQ(g05->fitInterval_h, 4);
  EXPECT_DOUBLE_EQ(g05->accuracy_m, 2.0);
  // BeiDou C01 (GEO -> D2): toc 08:00:00 BDT = 08:00:14 GPST, toe 115200 s BDT likewise.
  const KeplerEphemeris* c01 = findKepler(nav, "C01", gpst(2024, 6, 24, 8, 0, 14));
  ASSERT_NE(c01, nullptr);
  EXPECT_EQ(c01->message, NavMessage::D2);
  EXPECT_EQ(c01->toe, gpst(2024, 6, 24, 8, 0, 14));
  EXPECT_DOUBLE_EQ(c01->toeSow_s, 115200.0);
  EXPECT_DOUBLE_EQ(c01->tgd_s[0], -4.9e-09);
  EXPECT_DOUBLE_EQ(c01->tgd_s[1], -1.0e-08);
  EXPECT_NEAR(c01->transmissionTime - gpst(2024, 6, 24, 8, 0, 41.6), 0.0, 1e-6);  // 115227.6 s BDT
  for (const auto& k : nav.kepler)
    if (k.sat.sys == GnssSystem::BeiDou) {
      EXPECT_EQ(k.message, isBeidouGeo(k.sat) ? NavMessage::D2 : NavMessage::D1);
    }
  // QZSS J02 health word 1 (L1C/B bit) read as written.
  const KeplerEphemeris* j02 = findKepler(nav, "J02", gpst(2024, 6, 24, 9, 0, 0));
  ASSERT_NE(j02, nullptr);
  EXPECT_EQ(j02->health, 1);
  // GLONASS R01: toc 08:15:00 UTC = 08:15:18 GPST; frame time 115200 s of the UTC week = Mon 08:00 UTC.
  const GlonassEphemeris* r01 = nullptr;
  for (const auto& g : nav.glonass)
    if (g.sat == SatId(GnssSystem::GLONASS, 1) && g.toe == gpst(2024, 6, 24, 8, 15, 18)) r01 = &g;
  ASSERT_NE(r01, nullptr);
  EXPECT_EQ(r01->frameTime, gpst(2024, 6, 24, 8, 0, 18));
  EXPECT_DOUBLE_EQ(r01->tauN_s, 8.934084326029e-05);
  EXPECT_DOUBLE_EQ(r01->gammaN, 9.094947017729e-13);
  EXPECT_DOUBLE_EQ(r01->pos_m.x(), -1.373688769531e+04 * 1e3);
  EXPECT_DOUBLE_EQ(r01->vel_mps.z(), -1.386628150940e+00 * 1e3);
  EXPECT_DOUBLE_EQ(r01->acc_mps2.y(), 1.862645149231e-09 * 1e3);
  EXPECT_EQ(r01->frequencyChannel, 1);
  EXPECT_EQ(r01->health, 0);
}

TEST(RinexNav, SpirentGalileoFnavClockAndSisa25) {
  GSS_REQUIRE_DATASET(path, "sim-spirent-stuttgart-2023/RINEX_EN_Spirent.23L");
  const NavigationData nav = readRinexNav(path);
  ASSERT_FALSE(nav.kepler.empty());
  for (const auto& k : nav.kepler) {
    EXPECT_EQ(k.dataSources, 263);
    EXPECT_EQ(k.message, NavMessage::FNAV);  // bit 8: clock for E5a,E1
  }
  const KeplerEphemeris* e01 = findKepler(nav, "E01", gpst(2023, 1, 8, 10, 0, 0));
  ASSERT_NE(e01, nullptr);
  EXPECT_DOUBLE_EQ(e01->accuracy_m, 25.0);
  EXPECT_DOUBLE_EQ(e01->tgd_s[0], 2.328306436539e-10);
  EXPECT_TRUE(nav.iono.hasGalileoNequick);
  EXPECT_DOUBLE_EQ(nav.iono.galileoAi[0], 100.0);  // "K 01" time mark after the coefficients
}

TEST(RinexNav, Rinex2GpsHeader) {
  GSS_REQUIRE_DATASET(path, "static-3km-geonet-2005/07590920.05n");
  const NavigationData nav = readRinexNav(path);
  EXPECT_EQ(nav.leapSeconds, 13);
  ASSERT_TRUE(nav.iono.hasGpsKlobuchar);
  EXPECT_DOUBLE_EQ(nav.iono.gpsAlpha[1], 1.4900e-08);
  EXPECT_DOUBLE_EQ(nav.iono.gpsBeta[0], 8.8060e+04);
  ASSERT_EQ(nav.timeCorrections.size(), 1u);
  EXPECT_DOUBLE_EQ(nav.timeCorrections[0].a0_s, -2.793967723850e-09);
  EXPECT_EQ(nav.timeCorrections[0].refWeek, 1061);
  // " 1 05  4  2  2  0  0.0": PRN 1, toe 525600 s of week 1316 = Saturday 2005-04-02 02:00.
  const KeplerEphemeris* g01 = findKepler(nav, "G01", gpst(2005, 4, 2, 2, 0, 0));
  ASSERT_NE(g01, nullptr);
  EXPECT_EQ(g01->toe, gpst(2005, 4, 2, 2, 0, 0));
  EXPECT_DOUBLE_EQ(g01->af0_s, 3.966595977540e-04);
  EXPECT_DOUBLE_EQ(g01->e, 5.957618006510e-03);
  EXPECT_EQ(g01->transmissionTime, GpsTime::fromWeekTow(1316, 519576));
}

namespace {

/** The record of `sat` at `epoch` ("2024 06 24 08 15 00") from a RINEX 3 file, lines verbatim. */
std::vector<std::string> recordOf(const std::vector<std::string>& lines, const std::string& start) {
  std::vector<std::string> rec;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i].rfind(start, 0) == 0) {
      rec.push_back(lines[i]);
      for (std::size_t j = i + 1; j < lines.size() && lines[j].rfind("    ", 0) == 0; ++j) rec.push_back(lines[j]);
      break;
    }
  return rec;
}

std::string headerLine(const std::string& content, const std::string& label) {
  std::string s = content;
  s.resize(60, ' ');
  return s + label;
}

}  // namespace

TEST(RinexNav, Rinex2GlonassEqualsRinex3) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const auto lines = readLines(path);
  const auto rec = recordOf(lines, "R01 2024 06 24 08 15 00");
  ASSERT_EQ(rec.size(), 4u);
  std::vector<std::string> v2{headerLine("     2.11           G: GLONASS NAV DATA", "RINEX VERSION / TYPE"),
                              headerLine("    18", "LEAP SECONDS"), headerLine("", "END OF HEADER")};
  v2.push_back(" 1 24  6 24  8 15  0.0" + rec[0].substr(23));
  for (std::size_t i = 1; i < rec.size(); ++i) v2.push_back(rec[i].substr(1));  // 3X instead of 4X
  TempFile f(join(v2));
  const NavigationData nav2 = readRinexNav(f.path());
  ASSERT_EQ(nav2.glonass.size(), 1u);
  const GlonassEphemeris& g = nav2.glonass[0];
  EXPECT_EQ(g.sat, SatId(GnssSystem::GLONASS, 1));
  EXPECT_EQ(g.toe, gpst(2024, 6, 24, 8, 15, 18));
  EXPECT_EQ(g.frameTime, gpst(2024, 6, 24, 8, 0, 18));
  EXPECT_DOUBLE_EQ(g.pos_m.y(), -3.309238281250e+03 * 1e3);
  EXPECT_EQ(g.frequencyChannel, 1);
}

TEST(RinexNav, Rinex4RecordsFromRealData) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const auto lines = readLines(path);
  const NavigationData nav3 = readRinexNav(path);
  const auto g05 = recordOf(lines, "G05 2024 06 24 10 00 00");
  const auto r01 = recordOf(lines, "R01 2024 06 24 08 15 00");
  const auto c01 = recordOf(lines, "C01 2024 06 24 08 00 00");
  ASSERT_EQ(g05.size(), 8u);
  ASSERT_EQ(r01.size(), 4u);
  ASSERT_EQ(c01.size(), 8u);
  std::vector<std::string> v4{headerLine("     4.00           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE"),
                              headerLine("    18    18  2185     7", "LEAP SECONDS"), headerLine("", "END OF HEADER")};
  const auto append = [&v4](const std::string& head, const std::vector<std::string>& rec) {
    v4.push_back(head);
    v4.insert(v4.end(), rec.begin(), rec.end());
  };
  append("> EPH G05 LNAV", g05);
  append("> EPH G05 CNAV", g05);  // content irrelevant: skipped and counted
  auto r01v4 = r01;
  r01v4.push_back("     0.000000000000E+00 0.000000000000E+00 2.000000000000E+00 0.000000000000E+00");
  append("> EPH R01 FDMA", r01v4);
  append("> EPH C01 D2", c01);
  append("> ION G01 LNAV", {"    2024 06 24 00 00 00 1.024454832077E-08 2.235174179077E-08-5.960464477539E-08",
                          "    -1.192092895508E-07 9.625600000000E+04 1.310720000000E+05-6.553600000000E+04",
                          "    -5.898240000000E+05 0.000000000000E+00"});
  append("> STO G01 LNAV", {"    2024 06 24 00 00 00 GPUT              UTC(USNO)",
                          "     1.152000000000E+05 9.313225746155E-10 8.881784197001E-16 0.000000000000E+00"});
  append("> EOP G01 CNVX", {"    2024 06 24 00 00 00 1.0E-01 2.0E-01 3.0E-01", "     0 0 0 0", "     0 0 0 0"});
  TempFile f(join(v4));
  const NavigationData nav4 = readRinexNav(f.path());
  ASSERT_EQ(nav4.kepler.size(), 2u);
  ASSERT_EQ(nav4.glonass.size(), 1u);
  EXPECT_EQ(nav4.leapSeconds, 18);
  const KeplerEphemeris* a = findKepler(nav4, "G05", gpst(2024, 6, 24, 10, 0, 0));
  const KeplerEphemeris* b = findKepler(nav3, "G05", gpst(2024, 6, 24, 10, 0, 0));
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->toe, b->toe);
  EXPECT_EQ(a->m0_rad, b->m0_rad);
  EXPECT_EQ(a->transmissionTime, b->transmissionTime);
  EXPECT_EQ(findKepler(nav4, "C01", gpst(2024, 6, 24, 8, 0, 14))->message, NavMessage::D2);
  EXPECT_EQ(nav4.glonass[0].toe, gpst(2024, 6, 24, 8, 15, 18));
  ASSERT_TRUE(nav4.iono.hasGpsKlobuchar);
  EXPECT_DOUBLE_EQ(nav4.iono.gpsAlpha[3], -1.192092895508e-07);
  EXPECT_DOUBLE_EQ(nav4.iono.gpsBeta[0], 9.625600000000e+04);
  EXPECT_DOUBLE_EQ(nav4.iono.gpsBeta[3], -5.898240000000e+05);
  ASSERT_EQ(nav4.timeCorrections.size(), 1u);
  EXPECT_EQ(nav4.timeCorrections[0].type, "GPUT");
  EXPECT_DOUBLE_EQ(nav4.timeCorrections[0].a0_s, 9.313225746155e-10);
  EXPECT_EQ(nav4.warnings.total(), 2u) << nav4.warnings.summary();  // the CNAV and the EOP record
}

TEST(RinexNav, MissingTrailingFieldsReadAsZero) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  auto lines = readLines(path);
  std::vector<std::string> text;
  for (const auto& l : lines) {
    text.push_back(l);
    if (l.find("END OF HEADER") != std::string::npos) break;
  }
  auto rec = recordOf(lines, "G05 2024 06 24 10 00 00");
  rec[7] = rec[7].substr(0, 23);  // only the transmission time left on the last line
  rec[0] = rec[0].substr(0, 42);  // af1, af2 missing
  text.insert(text.end(), rec.begin(), rec.end());
  TempFile f(join(text));
  const NavigationData nav = readRinexNav(f.path());
  ASSERT_EQ(nav.kepler.size(), 1u);
  EXPECT_EQ(nav.kepler[0].af1_sps, 0.0);
  EXPECT_EQ(nav.kepler[0].fitInterval_h, 0.0);
  EXPECT_DOUBLE_EQ(nav.kepler[0].af0_s, -1.774230040610e-04);
}

TEST(RinexNav, BadInputNamesFileLineAndProblem) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const auto lines = readLines(path);
  std::size_t endOfHeader = 0;
  while (lines[endOfHeader].find("END OF HEADER") == std::string::npos) ++endOfHeader;
  const std::vector<std::string> header(lines.begin(), lines.begin() + long(endOfHeader) + 1);
  const std::size_t firstRecordLine = endOfHeader + 2;  // 1-based

  {  // truncated: the file ends inside the first record
    auto t = header;
    t.insert(t.end(), lines.begin() + long(endOfHeader) + 1, lines.begin() + long(endOfHeader) + 6);
    expectInputError(join(t), firstRecordLine + 4, "truncated GPS record: 4 of 7");
  }
  {  // non-numeric field on the third data line
    auto t = lines;
    t[endOfHeader + 3][30] = 'x';
    expectInputError(join(t), firstRecordLine + 2, "non-numeric field");
  }
  {  // unknown version
    auto t = lines;
    t[0].replace(0, 9, "     5.00");
    expectInputError(join(t), 1, "unsupported RINEX version 5.00");
  }
  {  // no END OF HEADER
    const std::vector<std::string> t(header.begin(), header.end() - 1);
    expectInputError(join(t), t.size(), "missing END OF HEADER");
  }
  {  // unknown system letter
    auto t = lines;
    t[endOfHeader + 1][0] = 'X';
    expectInputError(join(t), firstRecordLine, "unknown satellite system 'X'");
  }
  {  // bad epoch
    auto t = lines;
    t[endOfHeader + 1].replace(9, 2, "13");
    expectInputError(join(t), firstRecordLine, "invalid epoch");
  }
  expectInputError("not a rinex file\n", 1, "not a RINEX file");
}

TEST(RinexNav, ObservationFileGivenAsNavigation) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/rover.obs");
  try {
    readRinexNav(path);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1u);
    EXPECT_NE(e.problem().find("observation file"), std::string::npos) << e.what();
  }
}

TEST(RinexNav, RandomCorruptionNeverCrashesNorYieldsNaN) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.nav");
  const auto lines = readLines(path);
  std::mt19937 rng(12345);
  const std::string alphabet = " 0123456789.-+DEx>GRECJ\t";
  int parsed = 0;
  for (int iter = 0; iter < 300; ++iter) {
    auto t = lines;
    const int edits = 1 + int(rng() % 6);
    for (int e = 0; e < edits; ++e) {
      auto& l = t[rng() % t.size()];
      switch (rng() % 4) {
        case 0: if (!l.empty()) l[rng() % l.size()] = alphabet[rng() % alphabet.size()]; break;
        case 1: l = l.substr(0, rng() % (l.size() + 1)); break;
        case 2: t.erase(t.begin() + long(rng() % t.size())); break;
        default: l += std::string(rng() % 30, '9'); break;
      }
    }
    TempFile f(join(t));
    try {
      const NavigationData nav = readRinexNav(f.path());
      ++parsed;
      for (const auto& k : nav.kepler) {
        const SatelliteState s = keplerSatelliteState(k, k.toe + 600.0);
        ASSERT_TRUE(s.pos_m.allFinite() && s.vel_mps.allFinite() && std::isfinite(s.clockBias_s)) << k.sat.toString();
      }
      for (const auto& g : nav.glonass) {
        const SatelliteState s = glonassSatelliteState(g, g.toe + 600.0);
        ASSERT_TRUE(s.pos_m.allFinite() && std::isfinite(s.clockBias_s)) << g.sat.toString();
      }
    } catch (const InputError&) {
    }
  }
  EXPECT_GT(parsed, 10);  // many single edits stay parseable
}
