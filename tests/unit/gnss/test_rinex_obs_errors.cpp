// RinexObsReader on bad input: InputError naming file and line (and column where it applies);
// never a crash or a hang on truncated or mutated files.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "gss/gnss/rinex_obs.h"
#include "rinex_obs_test_util.h"
#include "test_paths.h"

using namespace gss::gnss;
using gss::test::fld;
using gss::test::hdr;
using gss::test::StringLineReader;
using gss::test::TempFile;

namespace {

const std::string kHeader = hdr("     3.04           OBSERVATION DATA    G", "RINEX VERSION / TYPE") +  // line 1
                            hdr("G    2 C1C L1C", "SYS / # / OBS TYPES") +                          // line 2
                            hdr("  2024     1     2     3     4    5.0000000     GPS", "TIME OF FIRST OBS") +
                            hdr("", "END OF HEADER");  // line 4

const std::string kHeader2 = hdr("     2.11           OBSERVATION DATA    G", "RINEX VERSION / TYPE") +
                             hdr("     2    C1    L1", "# / TYPES OF OBSERV") + hdr("", "END OF HEADER");  // 3 lines

const std::string kSat = "G01" + fld("20000000.123") + fld("105000000.456") + "\n";

/** Reads the whole text; returns what() of the InputError ("" if none). */
std::string errorOf(const std::string& text, const std::string& name = "bad.obs") {
  try {
    RinexObsReader rd(std::make_unique<StringLineReader>(text, name));
    ObservationEpoch ep;
    while (rd.next(ep)) {
    }
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::size_t errorLine(const std::string& text) {
  try {
    RinexObsReader rd(std::make_unique<StringLineReader>(text, "bad.obs"));
    ObservationEpoch ep;
    while (rd.next(ep)) {
    }
  } catch (const InputError& e) {
    return e.line();
  }
  return 0;
}

}  // namespace

TEST(RinexObsErrors, NavigationFileGivenAsObservation) {
  const std::string nav = hdr("     3.04           N: GNSS NAV DATA    M: MIXED", "RINEX VERSION / TYPE") + hdr("", "END OF HEADER");
  TempFile f("nav.rnx", nav);
  try {
    RinexObsReader rd(f.path());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), f.path() + ":1: not an observation file (type N)");
    EXPECT_EQ(e.line(), 1u);
  }
}

TEST(RinexObsErrors, SharedNavigationFileRejected) {
  GSS_REQUIRE_DATASET(path, "static-3km-geonet-2005/07590920.05n");
  EXPECT_THROW(RinexObsReader rd(path), InputError);
}

TEST(RinexObsErrors, UnsupportedVersionsAndNonRinex) {
  for (const char* v : {"     1.00", "     2.12", "     3.00", "     4.01", "     5.00", "      abc"}) {
    const std::string text = hdr(std::string(v) + "           OBSERVATION DATA    G", "RINEX VERSION / TYPE") + kHeader.substr(81);
    const std::string what = errorOf(text);
    EXPECT_NE(what.find("bad.obs:1: "), std::string::npos) << v << ": " << what;
  }
  EXPECT_EQ(errorOf(""), "bad.obs:1: empty file (no RINEX VERSION / TYPE line)");
  EXPECT_EQ(errorOf("hello world\n"), "bad.obs:1: not a RINEX file (first line is not RINEX VERSION / TYPE)");
  EXPECT_THROW(RinexObsReader rd("/nonexistent/file.obs"), InputError);
}

TEST(RinexObsErrors, MissingEndOfHeader) {
  const std::string text = kHeader.substr(0, 3 * 81);  // 3 lines, no END OF HEADER
  EXPECT_EQ(errorOf(text), "bad.obs:3: file ends before END OF HEADER");
}

TEST(RinexObsErrors, HeaderFieldsNotNumeric) {
  const std::string text = kHeader.substr(0, 2 * 81) + hdr("  1000000.0000  20000x0.0000  3000000.0000", "APPROX POSITION XYZ") +
                           kHeader.substr(2 * 81);
  const std::string what = errorOf(text);
  EXPECT_NE(what.find("bad.obs:3: APPROX POSITION XYZ: non-numeric field at column 15"), std::string::npos) << what;
  const std::string noTypes = kHeader.substr(0, 81) + kHeader.substr(2 * 81);
  EXPECT_EQ(errorOf(noTypes), "bad.obs:3: header has no SYS / # / OBS TYPES");
  // 14 types announced, 13 given, no continuation line.
  const std::string shortTypes = kHeader.substr(0, 81) +
                                 hdr("G   14 C1C L1C D1C S1C C2W L2W S2W C5Q L5Q S5Q C2L L2L S2L", "SYS / # / OBS TYPES") +
                                 kHeader.substr(2 * 81);
  EXPECT_EQ(errorLine(shortTypes), 2u);
  const std::string badCount = kHeader.substr(0, 81) + hdr("G    x C1C L1C", "SYS / # / OBS TYPES") + kHeader.substr(2 * 81);
  EXPECT_EQ(errorLine(badCount), 2u);
}

TEST(RinexObsErrors, TruncatedEpochNamesTheEpochLine) {
  const std::string text = kHeader + "> 2024 01 02 03 04  5.0000000  0 12\n" + kSat + kSat;  // epoch at line 5
  EXPECT_EQ(errorOf(text), "bad.obs:5: epoch announces 12 satellites but the file ends after 2");
  const std::string text2 = kHeader2 + " 24  1  2  3  4  5.0000000  0  2G01G02\n" + fld("1.0") + "\n";  // epoch at line 4
  EXPECT_EQ(errorLine(text2), 4u);
  const std::string list2 = kHeader2 + " 24  1  2  3  4  5.0000000  0 14G01G02G03G04G05G06G07G08G09G10G11G12\n";
  EXPECT_EQ(errorLine(list2), 4u);
  const std::string event = kHeader + "> 2024 01 02 03 04  5.0000000  4  3\n" + hdr("c", "COMMENT");
  EXPECT_EQ(errorLine(event), 5u);
}

TEST(RinexObsErrors, GarbageInEpochLinesNamesLineAndColumn) {
  const std::string good = "> 2024 01 02 03 04  5.0000000  0  1\n" + kSat;
  EXPECT_EQ(errorOf(kHeader + good + "> 2024 01 0x 03 04  6.0000000  0  1\n" + kSat),
            "bad.obs:7: epoch line: non-numeric day at column 11: '0x'");
  EXPECT_EQ(errorOf(kHeader + "> 2024 01 02 03 04  5.00a0000  0  1\n" + kSat),
            "bad.obs:5: epoch line: non-numeric seconds at column 19: '  5.00a0000'");
  EXPECT_EQ(errorOf(kHeader + "> 2024 01 02 03 04  5.0000000  7  1\n" + kSat),
            "bad.obs:5: epoch line: invalid epoch flag '7' at column 32");
  EXPECT_EQ(errorOf(kHeader + "> 2024 13 02 03 04  5.0000000  0  1\n" + kSat), "bad.obs:5: invalid epoch date/time");
  EXPECT_EQ(errorOf(kHeader + "> 2024 01 02 03 04  5.0000000  0  1       0.00x\n" + kSat),
            "bad.obs:5: epoch line: non-numeric receiver clock offset at column 42: ' 0.00x'");
  EXPECT_EQ(errorOf(kHeader + ">                              0  1\n" + kSat), "bad.obs:5: epoch line: missing seconds");
  // RINEX 2: a malformed satellite in the list, and a non-numeric observation field.
  EXPECT_EQ(errorOf(kHeader2 + " 24  1  2  3  4  5.0000000  0  2G01Gx2\n"),
            "bad.obs:4: epoch line: malformed satellite at column 36: 'Gx2'");
  EXPECT_EQ(errorOf(kHeader2 + " 24  1  2  3  4  5.0000000  0  1G01\n" + fld("20000000.123") + fld("1050000o0.456") + "\n"),
            "bad.obs:5: non-numeric observation field at column 17: ' 1050000o0.456'");
  EXPECT_EQ(errorOf(kHeader2 + " 24  1  2  3  4  5.0000000  0  1G01\n" + fld("20000000.123") + fld("105000000.456", 'x') + "\n"),
            "bad.obs:5: non-numeric observation field at column 31: 'x'");
}

TEST(RinexObsErrors, AbsurdSatelliteCounts) {
  EXPECT_EQ(errorOf(kHeader + "> 2024 01 02 03 04  5.0000000  0250\n" + kSat),
            "bad.obs:5: epoch line: 250 satellites (more than 200)");
  EXPECT_EQ(errorOf(kHeader + "> 2024 01 02 03 04  5.0000000  0 -5\n" + kSat), "bad.obs:5: epoch line: negative count");
  EXPECT_EQ(errorLine(kHeader2 + " 24  1  2  3  4  5.0000000  0999G01\n"), 4u);
}

TEST(RinexObsErrors, EveryTruncationAndMutationIsCleanlyHandled) {
  // A file with continuation lines, events and both record kinds; every prefix of it and many
  // random byte mutations must either read or throw InputError (ASan/UBSan builds check the rest).
  std::string text = kHeader.substr(0, 81) +
                     hdr("G   14 C1C L1C D1C S1C C2W L2W S2W C5Q L5Q S5Q C2L L2L S2L", "SYS / # / OBS TYPES") +
                     hdr("       X1", "SYS / # / OBS TYPES") + hdr("  1 R01  1", "GLONASS SLOT / FRQ #") +
                     hdr("G L2L -0.25000  02 G01 G02", "SYS / PHASE SHIFT") + kHeader.substr(2 * 81);
  for (int e = 0; e < 4; ++e) {
    text += "> 2024 01 02 03 04 " + std::to_string(10 + e) + ".0000000  0  2       0.000000001\n";
    text += "G01" + fld("20000000.123", ' ', '7') + fld("105000000.456", '1', '7') + fld("-1.5") + fld("45.0") + "\n";
    text += "G02" + fld("20000000.123") + "\n";
    if (e == 1) text += "> 2024 01 02 03 04 11.5000000  3  1\n" + hdr("NEW", "MARKER NAME");
  }
  std::string text2 = kHeader2;
  for (int e = 0; e < 3; ++e) text2 += " 24  1  2  3  4 " + std::to_string(10 + e) + ".0000000  0  1G01\n" + fld("1.0") + fld("2.0", '1') + "\n";
  for (const std::string* t : {&text, &text2}) {
    for (std::size_t n = 0; n <= t->size(); ++n) {
      const std::string prefix = t->substr(0, n);
      try {
        RinexObsReader rd(std::make_unique<StringLineReader>(prefix, "p.obs"));
        ObservationEpoch ep;
        while (rd.next(ep)) {
        }
      } catch (const InputError&) {
      }
    }
    std::mt19937 rng(12345);
    const char alphabet[] = " 0123456789.-+>GREJCSX\n\tx\x01\xff";
    for (int trial = 0; trial < 3000; ++trial) {
      std::string m = *t;
      const int edits = 1 + int(rng() % 4);
      for (int k = 0; k < edits; ++k) m[rng() % m.size()] = alphabet[rng() % (sizeof alphabet - 1)];
      try {
        RinexObsReader rd(std::make_unique<StringLineReader>(m, "m.obs"));
        ObservationEpoch ep;
        std::size_t guard = 0;
        while (rd.next(ep)) {
          ASSERT_LT(++guard, 100u);
          for (const auto& s : ep.satellites) ASSERT_LE(std::size_t(s.firstSignal) + s.numSignals, ep.signals.size());
        }
      } catch (const InputError&) {
      }
    }
  }
}
