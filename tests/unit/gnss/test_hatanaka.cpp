// Hatanaka compact RINEX: hand-worked cases from the format description, excerpts of real
// third-party CRINEX files, bad input, the public opener, and round trips on the shared datasets.
#include <gtest/gtest.h>
#include <zlib.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "gss/gnss/error.h"
#include "gss/gnss/hatanaka.h"
#include "gss/gnss/line_reader.h"
#include "test_paths.h"

namespace gss::gnss {
namespace {

std::string pad(std::string s, std::size_t n) {
  s.resize(std::max(s.size(), n), ' ');
  return s;
}
std::string headerLine(const std::string& content, const std::string& label) { return pad(content, 60) + label; }
std::string sp(std::size_t n) { return std::string(n, ' '); }

std::string joinLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) lines.push_back(l);
  return lines;
}

std::vector<std::string> decodeLines(const std::string& compact, const std::string& name = "test.crx") {
  CrxDecoder decoder(std::make_unique<MemoryLineReader>(compact.data(), compact.size(), name));
  std::vector<std::string> lines;
  std::string line;
  while (decoder.getLine(line)) lines.push_back(line);
  return lines;
}

std::vector<std::string> encodeLines(const std::vector<std::string>& rinex) {
  std::ostringstream out;
  CrxEncoder encoder(out, "test.rnx", "01-Jan-22 00:00");
  for (const auto& l : rinex) encoder.putLine(l);
  encoder.finish();
  return splitLines(out.str());
}

const std::string kCrinex1 = "1.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE";
const std::string kCrinex3 = "3.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE";
const std::string kProg = "gssrtk crx 1.0                          01-Jan-22 00:00     CRINEX PROG / DATE";

// ---- Hand-made RINEX 2 case (CRINEX 1.0) -------------------------------------------------------
// Two satellites, C1 and L1, four epochs with a receiver clock offset.
//  G03 C1 (x1000): 20000000000, 20000100500, 20000202000, 20000304250
//      first differences 100500, 101500, 102250; second 1000, 750; third -250
//  G03 L1: 105000000125, 105000528250, 105001057000, 105001586375
//      first 528125, 528750, 529375; second 625, 625; third 0
//  clock (ns): 123456, 123556, 123656, 123760 -> 100; 0; 4
//  G07: L1 blank at epoch 2 (arc restarts "3&" at epoch 3), G07 gone and G11 new at epoch 4.
//  G03 L1 flags: " 7" -> LLI 1 at epoch 3 ("  1") -> LLI blank, SSI 6 at epoch 4 ("  &6").
std::vector<std::string> rinex2Case() {
  return {
      headerLine("     2.11           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE"),
      headerLine("     2    C1    L1", "# / TYPES OF OBSERV"),
      headerLine("", "END OF HEADER"),
      pad(" 05  4  2  0  0  0.0000000  0  2G03G07", 68) + " 0.000123456",
      "  20000000.000 7 105000000.125 7",
      "  22000000.000   115000000.000",
      pad(" 05  4  2  0  0 30.0000000  0  2G03G07", 68) + " 0.000123556",
      "  20000100.500 7 105000528.250 7",
      "  22000050.000",
      pad(" 05  4  2  0  1  0.0000000  0  2G03G07", 68) + " 0.000123656",
      "  20000202.000 7 105001057.00017",
      "  22000100.000   115000525.000",
      pad(" 05  4  2  0  1 30.0000000  0  2G03G11", 68) + " 0.000123760",
      "  20000304.250 7 105001586.375 6",
      "  23000000.000 5",
  };
}

std::vector<std::string> compact1Case() {
  const auto r = rinex2Case();
  return {
      kCrinex1, kProg, r[0], r[1], r[2],
      "&05  4  2  0  0  0.0000000  0  2G03G07",  // full line: '&' replaces the leading blank
      "3&123456",
      "3&20000000000 3&105000000125  7 7",  // new satellite: flags against blanks
      "3&22000000000 3&115000000000",
      sp(16) + "3",  // only the tens of seconds change
      "100",
      "100500 528125",
      "50000",  // L1 blank: empty field, nothing after it
      sp(14) + "1 &",  // minute 0 -> 1, tens of seconds 3 -> blank
      "0",
      "1000 625   1",
      "0 3&115000525000",
      sp(16) + "3" + sp(19) + "11",  // G07 -> G11
      "4",
      "-250 0   &6",
      "3&23000000000   5",
  };
}

TEST(Hatanaka, EncodesHandWorkedRinex2Case) {
  EXPECT_EQ(encodeLines(rinex2Case()), compact1Case());
}

TEST(Hatanaka, DecodesHandWorkedRinex2Case) {
  EXPECT_EQ(decodeLines(joinLines(compact1Case())), rinex2Case());
}

// ---- Hand-made RINEX 3 case (CRINEX 3.0) -------------------------------------------------------
// G05 disappears, G09 appears (L1C blank), E11 L1X appears; LLI/SSI changes; clock offset; an
// event (flag 4, two header records) after which every arc restarts.
std::vector<std::string> rinex3Case() {
  return {
      headerLine("     3.04           OBSERVATION DATA    M", "RINEX VERSION / TYPE"),
      headerLine("G    2 C1C L1C", "SYS / # / OBS TYPES"),
      headerLine("E    3 C1X L1X S1X", "SYS / # / OBS TYPES"),
      headerLine("", "END OF HEADER"),
      pad("> 2022 01 01 00 00  0.0000000  0  2", 41) + " 0.000000123456",
      "G05  21000000.000 8 110000000.000 8",
      "E11  25000000.500  " + sp(16) + "        45.250",
      pad("> 2022 01 01 00 00 30.0000000  0  3", 41) + " 0.000000123556",
      "G05  21000100.000 8 110000525.50017",
      "G09  22000000.000 6",
      "E11  25000050.250   131000000.000 5        45.500",
      "> 2022 01 01 00 00 45.0000000  4  2",
      headerLine("NEW MARKER AFTER EVENT", "COMMENT"),
      headerLine("GSS2", "MARKER NAME"),
      pad("> 2022 01 01 00 01  0.0000000  0  2", 41) + " 0.000000123800",
      "G09  22000200.000 6 115000000.000 6",
      "E11  25000100.000   131000526.000 5",
  };
}

std::vector<std::string> compact3Case() {
  const auto r = rinex3Case();
  return {
      kCrinex3, kProg, r[0], r[1], r[2], r[3],
      "> 2022 01 01 00 00  0.0000000  0  2      G05E11",
      "3&123456",
      "3&21000000000 3&110000000000 &8&8",  // CRINEX 3 new satellite: all flags, blanks as '&'
      "3&25000000500  3&45250 &&&&&&",
      sp(19) + "3" + sp(14) + "3" + sp(9) + "G09E11",
      "100",
      "100000 525500   17",
      "3&22000000000  &6&&",
      "49750 3&131000000000 250    5",
      r[11], r[12], r[13],  // event line and its records verbatim
      "> 2022 01 01 00 01  0.0000000  0  2      G09E11",  // full line after the event
      "3&123800",
      "3&22000200000 3&115000000000 &6&6",
      "3&25000100000 3&131000526000  &&&5&&",
  };
}

TEST(Hatanaka, EncodesHandWorkedRinex3Case) {
  EXPECT_EQ(encodeLines(rinex3Case()), compact3Case());
}

TEST(Hatanaka, DecodesHandWorkedRinex3Case) {
  EXPECT_EQ(decodeLines(joinLines(compact3Case())), rinex3Case());
}

TEST(Hatanaka, DecoderSkipsCrinex3EscapeLinesAndReportsCompactLineNumbers) {
  auto c = compact3Case();
  c.insert(c.begin() + 6, "& comment line written by some tool");
  const std::string text = joinLines(c);
  CrxDecoder decoder(std::make_unique<MemoryLineReader>(text.data(), text.size(), "x.crx"));
  std::string line;
  std::vector<std::size_t> numbers;
  std::vector<std::string> lines;
  while (decoder.getLine(line)) {
    lines.push_back(line);
    numbers.push_back(decoder.lineNumber());
  }
  EXPECT_EQ(lines, rinex3Case());
  ASSERT_EQ(numbers.size(), 17u);
  EXPECT_EQ(numbers[0], 3u);  // RINEX VERSION / TYPE is compact line 3
  EXPECT_EQ(numbers[4], 8u);  // first epoch line (after the escape line 7)
  EXPECT_EQ(numbers[6], 11u); // E11 of epoch 1
}

// ---- Real third-party CRINEX (RNX2CRX 4.0.7 output), a few lines each --------------------------
// gwbres/hatanaka data/CRINEX1/zegv0010.21d with zegv0010.21o (the satellite list cut to the
// first three satellites; their data lines are verbatim).
TEST(Hatanaka, DecodesRealCrinex1Excerpt) {
  const std::vector<std::string> header = {
      "     2.11           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE",
      "    11    C1    C2    C5    L1    L2    L5    P1    P2    S1# / TYPES OF OBSERV",
      "          S2    S5                                          # / TYPES OF OBSERV",
      "                                                            END OF HEADER",
  };
  std::vector<std::string> crx = {kCrinex1, "RNX2CRX ver.4.0.7                       02-Jan-21 00:01     CRINEX PROG / DATE"};
  crx.insert(crx.end(), header.begin(), header.end());
  for (const char* l : {
           "&21 01 01 00 00 00.0000000  0  3G07G08G10",
           "",
           "3&24178026635 3&24178024891  3&127056391699 3&99004963017  3&24178026139 3&24178024181 3&38066 3&22286   6 6  0603   3 3",
           "3&21866748928 3&21866750407 3&21866747537 3&114910552082 3&89540700326 3&85809828276 3&21866748200 3&21866749482 3&45759 3&49525 3&52161  7 7 8070808 8 8",
           "3&21458907960 3&21458908454 3&21458905489 3&112767333297 3&87870655272 3&84209365438 3&21458907312 3&21458908425 3&50526 3&55388 3&53157  8 7 8080908 9 9",
           "                3",
           "",
           "3750564 3750172  19705820 15355171  3750569 3750731 499 495",
           "-14353257 -14353124 -14353295 -75426301 -58773738 -56324826 -14353257 -14353402 149 -428 -354",
           "-9325292 -9325366 -9325252 -49004146 -38185037 -36593988 -9325292 -9325223 143 -222 -316",
       })
    crx.push_back(l);
  std::vector<std::string> expected = header;
  for (const char* l : {
           " 21 01 01 00 00 00.0000000  0  3G07G08G10",
           "  24178026.635 6  24178024.891 6                 127056391.69906  99004963.01703",
           "                  24178026.139 3  24178024.181 3        38.066          22.286",
           "",
           "  21866748.928 7  21866750.407 7  21866747.537 8 114910552.08207  89540700.32608",
           "  85809828.27608  21866748.200 8  21866749.482 8        45.759          49.525",
           "        52.161",
           "  21458907.960 8  21458908.454 7  21458905.489 8 112767333.29708  87870655.27209",
           "  84209365.43808  21458907.312 9  21458908.425 9        50.526          55.388",
           "        53.157",
           " 21 01 01 00 00 30.0000000  0  3G07G08G10",
           "  24181777.199 6  24181775.063 6                 127076097.51906  99020318.18803",
           "                  24181776.708 3  24181774.912 3        38.565          22.781",
           "",
           "  21852395.671 7  21852397.283 7  21852394.242 8 114835125.78107  89481926.58808",
           "  85753503.45008  21852394.943 8  21852396.080 8        45.908          49.097",
           "        51.807",
           "  21449582.668 8  21449583.088 7  21449580.237 8 112718329.15108  87832470.23509",
           "  84172771.45008  21449582.020 9  21449583.202 9        50.669          55.166",
           "        52.841",
       })
    expected.push_back(l);
  EXPECT_EQ(decodeLines(joinLines(crx)), expected);
  // And our encoder writes exactly RNX2CRX's data lines for the same RINEX.
  const auto ours = encodeLines(expected);
  ASSERT_EQ(ours.size(), crx.size());
  for (std::size_t i = 6; i < crx.size(); ++i) EXPECT_EQ(ours[i], crx[i]) << "compact line " << i + 1;
}

// gwbres/hatanaka data/CRINEX3/CHIO00GBR.crx with CHIO00GBR.rnx (satellite list cut to C05 and
// E07; E07 loses C1C, D1C, L1C and S1C at the second epoch). CRX2RNX writes a zero clock as
// "  .000000000000"; we write the leading zero (" 0.000000000000"), the same number.
TEST(Hatanaka, DecodesRealCrinex3Excerpt) {
  const std::vector<std::string> header = {
      "     3.04           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE",
      "C   12 C2X C6X C7X D2X D6X D7X L2X L6X L7X S2X S6X S7X      SYS / # / OBS TYPES",
      "E   16 C1C C5Q C7Q C8Q D1C D5Q D7Q D8Q L1C L5Q L7Q L8Q S1C  SYS / # / OBS TYPES",
      "       S5Q S7Q S8Q                                          SYS / # / OBS TYPES",
      "                                                            END OF HEADER",
  };
  std::vector<std::string> crx = {kCrinex3, "RNX2CRX ver.4.0.7                       28-Dec-21 01:03     CRINEX PROG / DATE"};
  crx.insert(crx.end(), header.begin(), header.end());
  for (const char* l : {
           "> 2021 12 21 00 00 00.0000000  0  2      C05E07",
           "3&0",
           "3&40374581705 3&40374581989 3&40374578697 3&14279 3&11619 3&10939 3&210241048643 3&170838070925 3&162571696636 3&38000 3&37563 3&37188 &&&&&&&&&&&&&6&6&6&&&&&&",
           "3&28912999380 3&28913002017 3&28912998444 3&28912999499 3&-1526241 3&-1140027 3&-1169571 3&-1154791 3&151938842303 3&113460821418 3&116420655269 3&114940748909 3&27938 3&33438 3&30000 3&34875 &&&&&&&&&&&&&&&&&4&5&5&5&&&&&&&&",
           "                   3",
           "0",
           "-72449 -72828 -73029 -847 -598 -543 -380008 -308806 -293848 63 187 -188",
           " 8758297 8757852 8757943  -9332 -9999 -9610  34368487 35265066 34816790  62 -937 -437                  &   4",
       })
    crx.push_back(l);
  std::vector<std::string> expected = header;
  for (const char* l : {
           "> 2021 12 21 00 00 00.0000000  0  2       0.000000000000",
           "C05  40374581.705    40374581.989    40374578.697          14.279          11.619          10.939   210241048.643 6 170838070.925 6 162571696.636 6        38.000          37.563          37.188",
           "E07  28912999.380    28913002.017    28912998.444    28912999.499       -1526.241       -1140.027       -1169.571       -1154.791   151938842.303 4 113460821.418 5 116420655.269 5 114940748.909 5        27.938          33.438          30.000          34.875",
           "> 2021 12 21 00 00 30.0000000  0  2       0.000000000000",
           "C05  40374509.256    40374509.161    40374505.668          13.432          11.021          10.396   210240668.635 6 170837762.119 6 162571402.788 6        38.063          37.750          37.000",
           "E07                  28921760.314    28921756.296    28921757.442                       -1149.359       -1179.570       -1164.401                   113495189.905 5 116455920.335 4 114975565.699 5                        33.500          29.063          34.438",
       })
    expected.push_back(l);
  EXPECT_EQ(decodeLines(joinLines(crx)), expected);
  const auto ours = encodeLines(expected);
  ASSERT_EQ(ours.size(), crx.size());
  for (std::size_t i = 7; i < crx.size(); ++i) EXPECT_EQ(ours[i], crx[i]) << "compact line " << i + 1;
}

// RINEX 2 with more than 12 satellites and a clock: the compact epoch line holds the whole list
// and the clock sits on its own line; the decoder rebuilds the 32-blank continuation line. Old
// files that start the continuation list in column 1 come back in the standard layout.
TEST(Hatanaka, Rinex2ContinuationLinesAndNegativeClock) {
  std::string list12, list2 = "G13G14";
  for (int prn = 1; prn <= 12; ++prn) list12 += (prn < 10 ? "G0" : "G") + std::to_string(prn);
  std::vector<std::string> r = {
      headerLine("     2.11           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE"),
      headerLine("     1    C1", "# / TYPES OF OBSERV"),
      headerLine("", "END OF HEADER"),
  };
  for (int epoch = 0; epoch < 2; ++epoch) {
    r.push_back(" 05  4  2  0  0 " + std::string(epoch ? "30" : " 0") + ".0000000  0 14" + list12 +
                (epoch ? "-0.000123400" : "-9.000123456"));
    r.push_back(sp(32) + list2);
    for (int s = 0; s < 14; ++s) r.push_back("  2" + std::to_string(1000000 + 1000 * s + epoch) + ".250");
  }
  const auto c = encodeLines(r);
  ASSERT_GE(c.size(), 8u);
  EXPECT_EQ(c[5], "&05  4  2  0  0  0.0000000  0 14" + list12 + list2);
  EXPECT_EQ(c[6], "3&-9000123456");
  EXPECT_EQ(c[7], "3&21000000250");
  EXPECT_EQ(c[5 + 2 + 14], sp(16) + "3");
  EXPECT_EQ(c[5 + 3 + 14], "9000000056");  // -123400 - (-9000123456)
  EXPECT_EQ(decodeLines(joinLines(c)), r);
  auto old = r;
  old[4] = list2;  // continuation list in column 1
  EXPECT_EQ(decodeLines(joinLines(encodeLines(old))), r);
}

// ---- Bad input -----------------------------------------------------------------------------------
void expectDecodeError(const std::vector<std::string>& crx, std::size_t line, const std::string& fragment) {
  try {
    decodeLines(joinLines(crx), "bad.crx");
    FAIL() << "no error; expected line " << line << ": " << fragment;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.crx");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Hatanaka, TruncatedStreamIsAnInputErrorWithLine) {
  auto c = compact1Case();
  c.resize(13);  // ends after "50000"... keep epoch 3's line and clock, drop its data lines
  c.push_back(sp(14) + "1 &");
  c.push_back("0");
  expectDecodeError(c, 16, "file ends inside an epoch");
  auto h = compact1Case();
  h.resize(4);  // inside the RINEX header
  expectDecodeError(h, 5, "file ends inside the RINEX header");
}

TEST(Hatanaka, GarbageDifferenceLinesAreInputErrorsWithLine) {
  auto c = compact1Case();
  c[12] = "1005x0 528125";  // line 13
  expectDecodeError(c, 13, "bad difference value");
  c = compact1Case();
  c[7] = "x&20000000000 3&105000000125";  // arc start without an order digit
  expectDecodeError(c, 8, "a digit must precede '&'");
  c = compact1Case();
  c[20] = "23000000000   5";  // new satellite G11 without "3&"
  expectDecodeError(c, 21, "without an arc initialisation");
  c = compact1Case();
  c[10] = "1" + std::string(25, '9');  // clock difference too long for int64
  expectDecodeError(c, 11, "receiver clock offset");
  c = compact1Case();
  c[9] = sp(16) + "3" + sp(12) + "999";  // 999 satellites announced, 2 listed
  expectDecodeError(c, 10, "satellite list shorter");
  c = compact1Case();
  c[5] = "&05  4  2  0  0  0.0000000  x  2G03G07";
  expectDecodeError(c, 6, "no event flag");
  c = compact1Case();
  c[7] = "3&9999999999999999 3&105000000125";  // does not fit F14.3
  expectDecodeError(c, 8, "out of the F14.3 range");
}

TEST(Hatanaka, WrongCrinexVersionIsAnInputErrorOnLine1) {
  auto c = compact1Case();
  c[0] = "2.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE";
  expectDecodeError(c, 1, "unsupported CRINEX version");
  c = compact1Case();
  c[0] = kCrinex3;  // CRINEX 3.0 holding RINEX 2
  expectDecodeError(c, 3, "CRINEX 3.0 must hold RINEX 3 or 4");
  c = compact1Case();
  c[0] = "     2.11           OBSERVATION DATA    G (GPS)             RINEX VERSION / TYPE";
  expectDecodeError(c, 1, "not a compact RINEX file");
}

TEST(Hatanaka, EventMustBeFollowedByAFullEpochLine) {
  auto c = compact3Case();
  c[18] = sp(19) + "3";  // the epoch after the event written as a difference
  expectDecodeError(c, 19, "must be a full (initialised) line");
}

TEST(Hatanaka, EncoderRejectsMalformedRinex) {
  auto r = rinex2Case();
  r[4] = "  20000000.00  7 105000000.125 7";  // not F14.3
  try {
    encodeLines(r);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5u);
    EXPECT_NE(std::string(e.what()).find("not F14.3"), std::string::npos) << e.what();
  }
  r = rinex2Case();
  r.resize(10);  // ends after an epoch line
  try {
    encodeLines(r);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 11u);
    EXPECT_NE(std::string(e.what()).find("inside an epoch"), std::string::npos) << e.what();
  }
}

// Random corruptions of valid compact files: only InputError may come out (the fuzz target does
// the same at scale under the sanitizers).
TEST(Hatanaka, CorruptedCompactFilesGiveInputErrorsOnly) {
  const std::string bases[] = {joinLines(compact1Case()), joinLines(compact3Case())};
  const std::string alphabet = " &-0123456789>\nG";
  std::mt19937 rng(12345);
  int errors = 0, decoded = 0;
  for (int iter = 0; iter < 4000; ++iter) {
    std::string t = bases[iter % 2];
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits && !t.empty(); ++e) {
      const std::size_t at = rng() % t.size();
      switch (rng() % 3) {
        case 0: t[at] = alphabet[rng() % alphabet.size()]; break;
        case 1: t.erase(at, 1 + rng() % 8); break;
        default: t.insert(at, 1, alphabet[rng() % alphabet.size()]); break;
      }
    }
    try {
      decodeLines(t);
      ++decoded;
    } catch (const InputError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 1000);
  EXPECT_GT(decoded, 10);
}

// ---- Through the public opener -----------------------------------------------------------------
std::filesystem::path tempDir() {
  auto d = std::filesystem::temp_directory_path() / ("gss_crx_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

std::vector<std::string> readAll(LineReader& r) {
  std::vector<std::string> lines;
  std::string l;
  while (r.getLine(l)) lines.push_back(l);
  return lines;
}

TEST(Hatanaka, OpenRinexTextDecodesPlainAndGzippedCrx) {
  const auto dir = tempDir();
  const std::string text = joinLines(compact3Case());
  const std::string plain = (dir / "case3.crx").string();
  {
    std::ofstream f(plain, std::ios::binary);
    f << text;
  }
  auto reader = openRinexText(plain);
  EXPECT_EQ(readAll(*reader), rinex3Case());
  const std::string gz = (dir / "case3.crx.gz").string();
  {
    gzFile f = gzopen(gz.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    gzwrite(f, text.data(), unsigned(text.size()));
    gzclose(f);
  }
  auto gzReader = openRinexText(gz);
  EXPECT_EQ(readAll(*gzReader), rinex3Case());
  EXPECT_EQ(gzReader->fileName(), gz);
  std::filesystem::remove_all(dir);
}

TEST(Hatanaka, CompressAndDecompressFilesIncludingGzipOutput) {
  const auto dir = tempDir();
  const std::string rnx = (dir / "case2.05o").string();
  {
    std::ofstream f(rnx, std::ios::binary);
    f << joinLines(rinex2Case());
  }
  const std::string crxGz = (dir / "case2.05d.gz").string();
  compressRinexFile(rnx, crxGz);
  EXPECT_FALSE(std::filesystem::exists(crxGz + ".tmp~"));
  auto r = openRinexText(crxGz);
  EXPECT_EQ(readAll(*r), rinex2Case());
  const std::string back = (dir / "back.05o").string();
  decompressCrxFile(crxGz, back);
  FileLineReader b(back);
  EXPECT_EQ(readAll(b), rinex2Case());
  // A failed conversion leaves no output and no temporary file.
  EXPECT_THROW(decompressCrxFile(rnx, (dir / "never.05o").string()), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "never.05o"));
  EXPECT_FALSE(std::filesystem::exists(dir / "never.05o.tmp~"));
  std::filesystem::remove_all(dir);
}

// ---- Round trip on every shared observation file ------------------------------------------------
std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

struct RoundTripStats {
  std::size_t lines = 0, exact = 0, trailingBlanksOnly = 0;
};

// The only difference allowed: trailing blanks of data-section lines (the format keeps none) and
// CR line ends. Header lines must be identical; files with neither come back byte for byte.
void roundTrip(const std::string& relative) {
  const std::string original = test::datasetPath(relative);
  if (original.empty()) {
    if (test::runningInCi()) FAIL() << "dataset missing in CI: " << relative;
    GTEST_SKIP() << "dataset not found: " << relative;
  }
  const auto dir = tempDir();
  const std::string crx = (dir / "rt.crx").string(), back = (dir / "rt.rnx").string();
  compressRinexFile(original, crx);
  decompressCrxFile(crx, back);

  FileLineReader a(original), b(back);
  RoundTripStats st;
  std::string la, lb;
  bool inHeader = true, hasCr = false;
  while (a.getLine(la)) {
    ASSERT_TRUE(b.getLine(lb)) << relative << ": decoded file ends before line " << a.lineNumber();
    ++st.lines;
    if (la == lb) {
      ++st.exact;
    } else {
      std::string trimmed = la;
      while (!trimmed.empty() && trimmed.back() == ' ') trimmed.pop_back();
      ASSERT_FALSE(inHeader) << relative << ": header line " << a.lineNumber() << " differs";
      ASSERT_EQ(lb, trimmed) << relative << ": line " << a.lineNumber();
      ++st.trailingBlanksOnly;
    }
    if (inHeader && la.size() >= 73 && la.compare(60, 13, "END OF HEADER") == 0) inHeader = false;
  }
  EXPECT_FALSE(b.getLine(lb)) << relative << ": decoded file has extra lines";
  const std::string origBytes = slurp(original);
  hasCr = origBytes.find('\r') != std::string::npos;
  if (!hasCr && st.trailingBlanksOnly == 0) {
    EXPECT_TRUE(origBytes == slurp(back)) << relative << ": bytes differ";
  }

  const double rnxSize = double(std::filesystem::file_size(original));
  const double crxSize = double(std::filesystem::file_size(crx));
  compressRinexFile(original, crx + ".gz");
  const double gzSize = double(std::filesystem::file_size(crx + ".gz"));
  std::printf("[ round trip ] %-52s %6zu lines: %6zu exact, %5zu trailing blanks only%s; crx %.1f%%, crx.gz %.1f%% of RINEX\n",
              relative.c_str(), st.lines, st.exact, st.trailingBlanksOnly, hasCr ? ", CRLF" : "",
              100.0 * crxSize / rnxSize, 100.0 * gzSize / rnxSize);
  EXPECT_LT(crxSize, 0.5 * rnxSize);
  std::filesystem::remove_all(dir);
}

TEST(HatanakaRoundTrip, NagoyaBase) { roundTrip("static-1m-nagoya-2024/base.obs"); }
TEST(HatanakaRoundTrip, NagoyaRover) { roundTrip("static-1m-nagoya-2024/rover.obs"); }
TEST(HatanakaRoundTrip, FujisawaStatic3034) { roundTrip("static-5km-fujisawa-2021/3034078M1.21O"); }
TEST(HatanakaRoundTrip, FujisawaStaticSept) { roundTrip("static-5km-fujisawa-2021/SEPT078M1.21O"); }
TEST(HatanakaRoundTrip, FujisawaKinematic3034) { roundTrip("kinematic-5km-fujisawa-2021/3034265G.21O"); }
TEST(HatanakaRoundTrip, FujisawaKinematicSept) { roundTrip("kinematic-5km-fujisawa-2021/SEPT265G.21O"); }
TEST(HatanakaRoundTrip, Geonet0759) { roundTrip("static-3km-geonet-2005/07590920.05o"); }
TEST(HatanakaRoundTrip, Geonet3040) { roundTrip("static-3km-geonet-2005/30400920.05o"); }
TEST(HatanakaRoundTrip, SpirentBase) { roundTrip("sim-spirent-stuttgart-2023/Base-static_MO_Spirent.obs"); }
TEST(HatanakaRoundTrip, SpirentRoverDynamic) { roundTrip("sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs"); }
TEST(HatanakaRoundTrip, SpirentRoverStatic) { roundTrip("sim-spirent-stuttgart-2023/Rover-static-2km-east_MO_Spirent.obs"); }

// Speed on the 3.9 MB Spirent file (printed; meaningful in Release builds).
TEST(HatanakaRoundTrip, EncodeDecodeSpeed) {
  GSS_REQUIRE_DATASET(path, "sim-spirent-stuttgart-2023/Base-static_MO_Spirent.obs");
  const std::string rinex = slurp(path);
  const auto lines = splitLines(rinex);
  using Clock = std::chrono::steady_clock;
  const int reps = 5;
  std::string compact;
  const auto t0 = Clock::now();
  for (int i = 0; i < reps; ++i) {
    std::ostringstream out;
    CrxEncoder enc(out, path, "01-Jan-22 00:00");
    for (const auto& l : lines) enc.putLine(l);
    enc.finish();
    compact = out.str();
  }
  const auto t1 = Clock::now();
  std::size_t decodedBytes = 0;
  for (int i = 0; i < reps; ++i) {
    CrxDecoder dec(std::make_unique<MemoryLineReader>(compact.data(), compact.size(), "spirent.crx"));
    std::string l;
    decodedBytes = 0;
    while (dec.getLine(l)) decodedBytes += l.size() + 1;
  }
  const auto t2 = Clock::now();
  const double mb = double(rinex.size()) / 1e6;
  const double encS = std::chrono::duration<double>(t1 - t0).count() / reps;
  const double decS = std::chrono::duration<double>(t2 - t1).count() / reps;
  std::printf("[ speed ] %.2f MB RINEX -> %.2f MB crx: encode %.1f MB/s, decode %.1f MB/s (of RINEX text)\n", mb,
              double(compact.size()) / 1e6, mb / encS, mb / decS);
  EXPECT_EQ(decodedBytes, rinex.size());
}

}  // namespace
}  // namespace gss::gnss
