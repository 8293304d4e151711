// RinexObsReader on small hand-written RINEX 2.11, 3.02, 3.04, 3.05 and 4.00 files covering the
// special cases: continuation lines, blank and short fields, unknown types and systems, epoch
// flags 1-6 (header events applied), duplicated/backwards epochs, time systems.
#include <gtest/gtest.h>

#include <cstdio>

#include "gss/gnss/rinex_obs.h"
#include "rinex_obs_test_util.h"

using namespace gss::gnss;
using gss::test::blankFld;
using gss::test::fld;
using gss::test::hdr;
using gss::test::TempFile;

namespace {

std::string ep3(int y, int mo, int d, int h, int mi, const char* sec, int flag, int n, const char* clock = nullptr) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "> %04d %02d %02d %02d %02d%11s  %d%3d", y, mo, d, h, mi, sec, flag, n);
  std::string s = buf;
  if (clock) s += std::string(6, ' ') + std::string(15 - std::string(clock).size(), ' ') + clock;
  return s + "\n";
}

/** RINEX 2 epoch line(s): satellites 12 per line, continuation lines indented by 32 columns. */
std::string ep2(int yy, int mo, int d, int h, int mi, const char* sec, int flag, const std::vector<std::string>& sats,
                const char* clock = nullptr) {
  char buf[128];
  std::snprintf(buf, sizeof buf, " %02d %2d %2d %2d %2d%11s  %d%3d", yy, mo, d, h, mi, sec, flag, int(sats.size()));
  std::string s = buf;
  for (std::size_t i = 0; i < sats.size(); ++i) {
    if (i > 0 && i % 12 == 0) {
      if (i == 12 && clock) s += std::string(68 - s.size(), ' ') + std::string(12 - std::string(clock).size(), ' ') + clock;
      s += "\n" + std::string(32, ' ');
    }
    s += sats[i];
  }
  if (sats.size() <= 12 && clock) s += std::string(68 - s.size(), ' ') + std::string(12 - std::string(clock).size(), ' ') + clock;
  return s + "\n";
}

const SignalObservation* sig(const ObservationEpoch& ep, GnssSystem sys, int prn, const char* code) {
  const SatelliteObservation* s = ep.find(SatId(sys, prn));
  return s ? ep.find(*s, SignalCode{code[0], code[1]}) : nullptr;
}

GpsTime gpst(int y, int mo, int d, int h, int mi, int s, double fraction = 0.0) {
  return GpsTime::fromSeconds(GpsTime::fromCalendar({y, mo, d, h, mi, double(s)}).wholeSeconds(), fraction);
}

std::string header304() {
  return hdr("     3.04           OBSERVATION DATA    M", "RINEX VERSION / TYPE") +
         hdr("gss test            tester              20240102 000000 UTC", "PGM / RUN BY / DATE") +
         hdr("a comment", "COMMENT") + hdr("SNIP", "MARKER NAME") + hdr("SNIP-01", "MARKER NUMBER") +
         hdr("GEODETIC", "MARKER TYPE") + hdr("obs                 agency", "OBSERVER / AGENCY") +
         hdr("123                 RX TYPE             1.0", "REC # / TYPE / VERS") +
         hdr("456                 ANT TYPE", "ANT # / TYPE") +
         hdr("  1000000.0000  2000000.0000  3000000.0000", "APPROX POSITION XYZ") +
         hdr("        0.1000        0.2000        0.3000", "ANTENNA: DELTA H/E/N") +
         hdr("G   14 C1C L1C D1C S1C C2W L2W S2W C5Q L5Q S5Q C2L L2L S2L", "SYS / # / OBS TYPES") +
         hdr("       X1", "SYS / # / OBS TYPES") +  // Septentrio channel numbers: ignored
         hdr("R    4 C1C L1C C2C L2C", "SYS / # / OBS TYPES") + hdr("S    2 C1C L1C", "SYS / # / OBS TYPES") +
         hdr("  9 R01  1 R02 -4 R03  5 R04  6 R05  1 R06 -4 R07  5 R08  6", "GLONASS SLOT / FRQ #") +
         hdr("    R09 -2", "GLONASS SLOT / FRQ #") +
         hdr("G L2L -0.25000  11 G01 G02 G03 G04 G05 G06 G07 G08 G09 G10", "SYS / PHASE SHIFT") +
         hdr("                   G11", "SYS / PHASE SHIFT") + hdr("G L1C", "SYS / PHASE SHIFT") +
         hdr("     1.000", "INTERVAL") + hdr("  2024     1     2     3     4    5.0000000     GPS", "TIME OF FIRST OBS") +
         hdr("    18", "LEAP SECONDS") + hdr("DBHZ", "SIGNAL STRENGTH UNIT") + hdr("", "END OF HEADER");
}

}  // namespace

TEST(RinexObsSnippets, Rinex304HeaderRecords) {
  TempFile f("h304.obs", header304());
  RinexObsReader rd(f.path());
  const RinexObsHeader& h = rd.header();
  EXPECT_DOUBLE_EQ(h.version, 3.04);
  EXPECT_EQ(h.satelliteSystem, 'M');
  EXPECT_EQ(h.programName, "gss test");
  EXPECT_EQ(h.runBy, "tester");
  EXPECT_EQ(h.markerName, "SNIP");
  EXPECT_EQ(h.markerNumber, "SNIP-01");
  EXPECT_EQ(h.markerType, "GEODETIC");
  EXPECT_EQ(h.observer, "obs");
  EXPECT_EQ(h.agency, "agency");
  EXPECT_EQ(h.receiverNumber, "123");
  EXPECT_EQ(h.receiverType, "RX TYPE");
  EXPECT_EQ(h.receiverVersion, "1.0");
  EXPECT_EQ(h.antennaNumber, "456");
  EXPECT_EQ(h.antennaType, "ANT TYPE");
  EXPECT_EQ(h.approxPosition_m, Eigen::Vector3d(1e6, 2e6, 3e6));
  EXPECT_EQ(h.antennaDeltaHen_m, Eigen::Vector3d(0.1, 0.2, 0.3));
  ASSERT_EQ(h.obsTypes[int(GnssSystem::GPS)].size(), 14u);
  EXPECT_EQ(h.obsTypes[int(GnssSystem::GPS)][13], "X1");
  EXPECT_EQ(h.obsTypes[int(GnssSystem::GLONASS)].size(), 4u);
  EXPECT_EQ(h.obsTypes[int(GnssSystem::SBAS)].size(), 2u);
  ASSERT_EQ(h.glonassChannels.size(), 9u);
  EXPECT_EQ(h.glonassChannels.at(SatId(GnssSystem::GLONASS, 9)), -2);
  ASSERT_EQ(h.phaseShifts.size(), 2u);
  EXPECT_EQ(h.phaseShifts[0].obsType, "L2L");
  EXPECT_DOUBLE_EQ(h.phaseShifts[0].shift_cyc, -0.25);
  ASSERT_EQ(h.phaseShifts[0].sats.size(), 11u);
  EXPECT_EQ(h.phaseShifts[0].sats[10], SatId(GnssSystem::GPS, 11));
  EXPECT_TRUE(h.phaseShifts[1].sats.empty());
  EXPECT_DOUBLE_EQ(h.interval_s, 1.0);
  EXPECT_EQ(h.timeOfFirstObs.second, 5.0);
  EXPECT_EQ(h.timeSystem, TimeSystem::GPS);
  EXPECT_EQ(h.leapSeconds, 18);
  EXPECT_EQ(h.signalStrengthUnit, "DBHZ");
  EXPECT_EQ(h.comments, std::vector<std::string>{"a comment"});
  EXPECT_EQ(h.lines.size(), 25u);
  EXPECT_EQ(rd.warnings().total(), 0u);
  ObservationEpoch ep;
  EXPECT_FALSE(rd.next(ep));  // no epochs: clean end
}

TEST(RinexObsSnippets, Rinex304EpochsFlagsAndSpecialFields) {
  std::string t = header304();
  // Epoch 1: full G01, short G02 with the ignored X1 field, GLONASS, SBAS (skipped), an unknown
  // system letter (counted), an all-blank satellite (omitted), a line ending in a short field.
  t += ep3(2024, 1, 2, 3, 4, "5.0000000", 0, 6, "0.000123456789");
  t += "G01" + fld("20000000.123", ' ', '7') + fld("105000000.456", '1', '7') + fld("-1234.567") + fld("45.000") +
       blankFld() + fld("82000000.789", '2', '5') + fld("40.250") + blankFld() + blankFld() + blankFld() +
       fld("20000001.500", ' ', '6') + blankFld() + "     33.5\n";
  t += "G02" + fld("21000000.000") + std::string(12 * 16, ' ') + fld("9.000") + "\n";
  t += "R02" + fld("21000000.000", ' ', '8') + fld("112000000.250", '5', '8') + "\n";
  t += "S20" + fld("38000000.000") + fld("200000000.000") + "\n";
  t += "X05" + fld("1.000") + "\n";
  t += "G03" + blankFld() + blankFld() + "\n";
  // Epoch 2: power failure, delivered with its flag.
  t += ep3(2024, 1, 2, 3, 4, "6.0000000", 1, 1) + "G01" + fld("20000000.223") + "\n";
  // Header events: 2 start moving, 3 new site (2 records), 4 header info with blank date (new G
  // types), 5 external event.
  t += ep3(2024, 1, 2, 3, 4, "6.5000000", 2, 0);
  t += ep3(2024, 1, 2, 3, 4, "6.6000000", 3, 2) + hdr("SITE2", "MARKER NAME") +
       hdr("  1000001.0000  2000002.0000  3000003.0000", "APPROX POSITION XYZ");
  t += ">                              4  2\n" + hdr("event comment", "COMMENT") + hdr("G    3 C1C L1C S1C", "SYS / # / OBS TYPES");
  t += ep3(2024, 1, 2, 3, 4, "6.7000000", 5, 0);
  // Epoch 3 in the new layout, then its cycle-slip record (flag 6, same time).
  t += ep3(2024, 1, 2, 3, 4, "7.0000000", 0, 1) + "G01" + fld("20000000.323") + fld("105000001.456") + fld("44.000") + "\n";
  t += ep3(2024, 1, 2, 3, 4, "7.0000000", 6, 1) + "G01" + blankFld() + fld("105000001.000", '1') + "\n";
  // A duplicated and a backwards epoch: skipped and counted.
  t += ep3(2024, 1, 2, 3, 4, "7.0000000", 0, 1) + "G01" + fld("1.000") + "\n";
  t += ep3(2024, 1, 2, 3, 4, "6.0000000", 0, 1) + "G01" + fld("2.000") + "\n";
  t += ep3(2024, 1, 2, 3, 4, "8.1234567", 0, 1) + "G01" + fld("20000000.423") + "\n\n";  // trailing blank line
  TempFile f("e304.obs", t);
  RinexObsReader rd(f.path());
  ObservationEpoch ep;

  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.time, gpst(2024, 1, 2, 3, 4, 5));
  EXPECT_EQ(ep.flag, EpochFlag::Ok);
  EXPECT_EQ(ep.receiverClockOffset_s, 0.000123456789);
  ASSERT_EQ(ep.satellites.size(), 3u);  // G01 G02 R02
  const SignalObservation* l1 = sig(ep, GnssSystem::GPS, 1, "1C");
  ASSERT_NE(l1, nullptr);
  EXPECT_EQ(l1->pseudorange_m, 20000000.123);
  EXPECT_EQ(l1->carrierPhase_cyc, 105000000.456);
  EXPECT_EQ(l1->doppler_Hz, -1234.567);
  EXPECT_EQ(l1->cn0_dBHz, 45.0);
  EXPECT_EQ(l1->lli, 1);
  EXPECT_EQ(l1->ssi, 7);
  const SignalObservation* l2w = sig(ep, GnssSystem::GPS, 1, "2W");
  ASSERT_NE(l2w, nullptr);
  EXPECT_FALSE(hasValue(l2w->pseudorange_m));
  EXPECT_EQ(l2w->carrierPhase_cyc, 82000000.789);
  EXPECT_EQ(l2w->cn0_dBHz, 40.25);
  EXPECT_EQ(l2w->lli, 2);
  EXPECT_EQ(l2w->ssi, 5);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "5Q"), nullptr);  // all blank: no signal
  const SignalObservation* l2l = sig(ep, GnssSystem::GPS, 1, "2L");
  ASSERT_NE(l2l, nullptr);
  EXPECT_EQ(l2l->pseudorange_m, 20000001.5);
  EXPECT_FALSE(hasValue(l2l->carrierPhase_cyc));
  EXPECT_EQ(l2l->ssi, 6);            // no phase: SSI of the code
  EXPECT_EQ(l2l->cn0_dBHz, 33.5);    // field cut short by the end of the line
  EXPECT_EQ(ep.find(*ep.find(SatId(GnssSystem::GPS, 2)), SignalCode{'1', 'C'})->pseudorange_m, 21000000.0);
  EXPECT_EQ(ep.find(SatId(GnssSystem::GPS, 2))->numSignals, 1);  // X1 value ignored
  const SatelliteObservation* r02 = ep.find(SatId(GnssSystem::GLONASS, 2));
  ASSERT_NE(r02, nullptr);
  EXPECT_TRUE(r02->glonassChannelKnown);
  EXPECT_EQ(r02->glonassChannel, -4);
  EXPECT_EQ(sig(ep, GnssSystem::GLONASS, 2, "1C")->lli, 5);
  EXPECT_EQ(ep.find(SatId(GnssSystem::SBAS, 20)), nullptr);
  EXPECT_EQ(ep.find(SatId(GnssSystem::GPS, 3)), nullptr);

  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.flag, EpochFlag::PowerFailure);
  EXPECT_EQ(ep.time, gpst(2024, 1, 2, 3, 4, 6));
  EXPECT_FALSE(hasValue(ep.receiverClockOffset_s));
  ASSERT_EQ(ep.satellites.size(), 1u);

  ASSERT_TRUE(rd.next(ep));  // events applied on the way
  EXPECT_EQ(rd.header().markerName, "SITE2");
  EXPECT_EQ(rd.header().approxPosition_m, Eigen::Vector3d(1000001.0, 2000002.0, 3000003.0));
  EXPECT_EQ(rd.header().comments.back(), "event comment");
  EXPECT_EQ(rd.header().obsTypes[int(GnssSystem::GPS)], (std::vector<std::string>{"C1C", "L1C", "S1C"}));
  EXPECT_EQ(rd.header().lines.size(), 25u);  // event records are not header lines
  EXPECT_EQ(ep.flag, EpochFlag::Ok);
  EXPECT_EQ(ep.time, gpst(2024, 1, 2, 3, 4, 7));
  ASSERT_NE(sig(ep, GnssSystem::GPS, 1, "1C"), nullptr);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "1C")->cn0_dBHz, 44.0);  // new layout: S1C is field 3

  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.flag, EpochFlag::CycleSlipRecords);
  EXPECT_EQ(ep.time, gpst(2024, 1, 2, 3, 4, 7));
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "1C")->lli, 1);

  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.time, gpst(2024, 1, 2, 3, 4, 8, 0.1234567));
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "1C")->pseudorange_m, 20000000.423);
  EXPECT_FALSE(rd.next(ep));
  EXPECT_EQ(rd.epochsRead(), 5u);

  const auto& w = rd.warnings().kinds();
  EXPECT_EQ(w.at("satellite of an unknown system (skipped)").first, 1u);
  EXPECT_EQ(w.at("epoch not after the previous one (skipped)").first, 2u);
  EXPECT_EQ(rd.warnings().total(), 3u);
}

TEST(RinexObsSnippets, Rinex304GarbageFieldSkipsOnlyThatSatellite) {
  std::string t = header304();
  t += ep3(2024, 1, 2, 3, 4, "5.0000000", 0, 3);
  t += "G01" + fld("20000000.123") + "\n";
  t += "G02" + fld("2000x000.123") + "\n";
  t += "G0?" + fld("20000000.123") + "\n";
  t += ep3(2024, 1, 2, 3, 4, "6.0000000", 0, 1) + "G01" + fld("20000000.223") + "\n";
  TempFile f("g304.obs", t);
  RinexObsReader rd(f.path());
  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  ASSERT_EQ(ep.satellites.size(), 1u);
  EXPECT_EQ(ep.satellites[0].sat, SatId(GnssSystem::GPS, 1));
  ASSERT_TRUE(rd.next(ep));
  EXPECT_FALSE(rd.next(ep));
  const auto& w = rd.warnings().kinds();
  ASSERT_EQ(w.count("unreadable observation field (satellite record skipped)"), 1u);
  // header304() has 25 lines: epoch line 26, G01 27, G02 28 with the bad field at column 4.
  EXPECT_NE(w.at("unreadable observation field (satellite record skipped)").second.find(":28 column 4"), std::string::npos);
  EXPECT_EQ(w.count("malformed satellite name (record skipped)"), 1u);
}

TEST(RinexObsSnippets, Rinex304EarlyNextEpochIsCountedNotFatal) {
  std::string t = header304();
  t += ep3(2024, 1, 2, 3, 4, "5.0000000", 0, 3) + "G01" + fld("20000000.123") + "\n";
  t += ep3(2024, 1, 2, 3, 4, "6.0000000", 0, 1) + "G01" + fld("20000000.223") + "\n";
  TempFile f("s304.obs", t);
  RinexObsReader rd(f.path());
  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.satellites.size(), 1u);
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.time, gpst(2024, 1, 2, 3, 4, 6));
  EXPECT_EQ(rd.warnings().kinds().count("epoch with fewer satellite records than announced"), 1u);
}

TEST(RinexObsSnippets, Rinex211ContinuationLinesAndMappedTypes) {
  std::string t = hdr("     2.11           OBSERVATION DATA    M (MIXED)", "RINEX VERSION / TYPE") +
                  hdr("gss test", "PGM / RUN BY / DATE") + hdr("R2SNIP", "MARKER NAME") +
                  hdr("  1000000.0000  2000000.0000  3000000.0000", "APPROX POSITION XYZ") +
                  hdr("        1.2340        0.0000        0.0000", "ANTENNA: DELTA H/E/N") +
                  hdr("    11    L1    L2    C1    P1    P2    D1    S1    S2    C2", "# / TYPES OF OBSERV") +
                  hdr("          T1    C5", "# / TYPES OF OBSERV") +
                  hdr("  2011     3    15     0     0    0.0000000     GPS", "TIME OF FIRST OBS") + hdr("", "END OF HEADER");
  const std::vector<std::string> sats = {"G01", "G02", "G03", "G04", "G05", "G06", "G07", "G08",
                                         "G09", "G10", "R01", "R02", "S20", "E11", " 12"};
  t += ep2(11, 3, 15, 0, 0, "0.0000000", 0, sats, "0.123456789");
  for (const std::string& s : sats) {
    if (s == "G01") {  // L1 L2 C1 P1 P2 / D1 S1 S2 C2 T1 / C5
      t += fld("110000000.123", '1', '6') + fld("85000000.456", '4') + fld("21000000.111") + fld("21000000.222") +
           fld("21000000.333") + "\n";
      t += fld("-100.500") + fld("45.500") + fld("33.250") + fld("21000000.444") + fld("99.000") + "\n";
      t += fld("21000000.555") + "\n";
    } else if (s == "G03") {
      t += "\n\n\n";  // every value blank: satellite omitted
    } else {
      t += fld("100000000.000") + fld("") + fld("22000000.000") + "\n\n" + fld("23000000.000", ' ', '3') + "\n";
    }
  }
  // Header event (flag 4, blank date): a COMMENT and a new types list that the next epochs use.
  t += "                            4  2\n" + hdr("new types follow", "COMMENT") + hdr("     2    C1    L1", "# / TYPES OF OBSERV");
  t += ep2(11, 3, 15, 0, 0, "30.0000000", 0, {"G01"}) + fld("21000000.111") + fld("110000001.123", ' ', '7') + "\n";
  t += ep2(11, 3, 15, 0, 0, "30.0000000", 6, {"G01"}) + fld("") + fld("110000001.000", '1') + "\n";
  t += ep2(11, 3, 15, 0, 1, "0.0000000", 1, {"G01"}) + fld("21000000.211") + "\n";
  TempFile f("r211.obs", t);
  RinexObsReader rd(f.path());
  const RinexObsHeader& h = rd.header();
  EXPECT_DOUBLE_EQ(h.version, 2.11);
  ASSERT_EQ(h.rinex2ObsTypes.size(), 11u);
  EXPECT_EQ(h.rinex2ObsTypes[10], "C5");
  EXPECT_EQ(h.obsTypes[int(GnssSystem::GPS)],
            (std::vector<std::string>{"L1C", "L2W", "C1C", "C1W", "C2W", "D1C", "S1C", "S2W", "C2X", "C5X"}));
  EXPECT_EQ(h.antennaDeltaHen_m.x(), 1.234);

  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.time, gpst(2011, 3, 15, 0, 0, 0));
  EXPECT_EQ(ep.receiverClockOffset_s, 0.123456789);
  // 15 listed: G03 omitted, S20 skipped -> 13 (the 15th, " 12", is GPS by RINEX 2 convention).
  ASSERT_EQ(ep.satellites.size(), 13u);
  EXPECT_EQ(ep.satellites.back().sat, SatId(GnssSystem::GPS, 12));
  EXPECT_EQ(ep.find(SatId(GnssSystem::GPS, 3)), nullptr);
  const SignalObservation* g1c = sig(ep, GnssSystem::GPS, 1, "1C");
  ASSERT_NE(g1c, nullptr);
  EXPECT_EQ(g1c->carrierPhase_cyc, 110000000.123);
  EXPECT_EQ(g1c->pseudorange_m, 21000000.111);
  EXPECT_EQ(g1c->doppler_Hz, -100.5);
  EXPECT_EQ(g1c->cn0_dBHz, 45.5);
  EXPECT_EQ(g1c->lli, 1);
  EXPECT_EQ(g1c->ssi, 6);
  const SignalObservation* g2w = sig(ep, GnssSystem::GPS, 1, "2W");
  ASSERT_NE(g2w, nullptr);
  EXPECT_EQ(g2w->carrierPhase_cyc, 85000000.456);
  EXPECT_EQ(g2w->pseudorange_m, 21000000.333);
  EXPECT_EQ(g2w->cn0_dBHz, 33.25);
  EXPECT_EQ(g2w->lli, 4);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "1W")->pseudorange_m, 21000000.222);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "2X")->pseudorange_m, 21000000.444);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "5X")->pseudorange_m, 21000000.555);  // third record line
  EXPECT_EQ(ep.find(SatId(GnssSystem::GPS, 1))->numSignals, 5);              // T1 ignored
  // Other satellites: first and third record lines filled, blank middle line.
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 2, "1C")->carrierPhase_cyc, 100000000.0);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 2, "5X")->pseudorange_m, 23000000.0);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 2, "5X")->ssi, 3);
  // GLONASS and Galileo map the same RINEX 2 types onto their own signals.
  EXPECT_EQ(sig(ep, GnssSystem::GLONASS, 2, "1C")->pseudorange_m, 22000000.0);
  EXPECT_FALSE(ep.find(SatId(GnssSystem::GLONASS, 2))->glonassChannelKnown);
  EXPECT_EQ(sig(ep, GnssSystem::Galileo, 11, "1X")->carrierPhase_cyc, 100000000.0);
  EXPECT_EQ(sig(ep, GnssSystem::Galileo, 11, "5X")->pseudorange_m, 23000000.0);

  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(rd.header().comments.back(), "new types follow");
  EXPECT_EQ(rd.header().rinex2ObsTypes, (std::vector<std::string>{"C1", "L1"}));
  EXPECT_EQ(ep.time, gpst(2011, 3, 15, 0, 0, 30));
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "1C")->carrierPhase_cyc, 110000001.123);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "1C")->ssi, 7);
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.flag, EpochFlag::CycleSlipRecords);
  EXPECT_EQ(sig(ep, GnssSystem::GPS, 1, "1C")->lli, 1);
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.flag, EpochFlag::PowerFailure);
  EXPECT_EQ(ep.time, gpst(2011, 3, 15, 0, 1, 0));
  EXPECT_FALSE(rd.next(ep));
  EXPECT_EQ(rd.warnings().total(), 0u) << rd.warnings().summary();
}

TEST(RinexObsSnippets, Rinex400BeidouTimeSystemAndB1c) {
  std::string t = hdr("     4.00           OBSERVATION DATA    C", "RINEX VERSION / TYPE") +
                  hdr("C    4 C1P L1P C2I L2I", "SYS / # / OBS TYPES") +
                  hdr("  2024     1     2     3     4    5.0000000     BDT", "TIME OF FIRST OBS") + hdr("", "END OF HEADER");
  t += ep3(2024, 1, 2, 3, 4, "5.5000000", 0, 1) + "C19" + fld("22000000.000") + fld("115000000.000") +
       fld("22000001.000") + fld("114000000.000") + "\n";
  TempFile f("b400.obs", t);
  RinexObsReader rd(f.path());
  EXPECT_EQ(rd.header().timeSystem, TimeSystem::BDT);
  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  // BDT = GPST - 14 s, so the GPST tag is 14 s later; the .5 stays exact.
  EXPECT_EQ(ep.time, gpst(2024, 1, 2, 3, 4, 19, 0.5));
  EXPECT_EQ(sig(ep, GnssSystem::BeiDou, 19, "1P")->carrierPhase_cyc, 115000000.0);  // B1C in 4.00
  EXPECT_EQ(sig(ep, GnssSystem::BeiDou, 19, "2I")->carrierPhase_cyc, 114000000.0);
}

TEST(RinexObsSnippets, Rinex302BeidouBand1IsB1I) {
  std::string t = hdr("     3.02           OBSERVATION DATA    C", "RINEX VERSION / TYPE") +
                  hdr("C    2 C1I L1I", "SYS / # / OBS TYPES") + hdr("C L1I  0.00000", "SYS / PHASE SHIFT") +
                  hdr("", "END OF HEADER");
  t += ep3(2024, 1, 2, 3, 4, "5.0000000", 0, 1) + "C06" + fld("22000000.000") + fld("115000000.000") + "\n";
  TempFile f("b302.obs", t);
  RinexObsReader rd(f.path());
  EXPECT_EQ(rd.header().obsTypes[int(GnssSystem::BeiDou)], (std::vector<std::string>{"C2I", "L2I"}));
  EXPECT_EQ(rd.header().phaseShifts.at(0).obsType, "L2I");
  EXPECT_EQ(rd.header().timeSystem, TimeSystem::BDT);  // single-system file without a time system
  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(sig(ep, GnssSystem::BeiDou, 6, "2I")->pseudorange_m, 22000000.0);
}

TEST(RinexObsSnippets, Rinex305GlonassTimeTags) {
  std::string t = hdr("     3.05           OBSERVATION DATA    R", "RINEX VERSION / TYPE") +
                  hdr("R    2 C1C L1C", "SYS / # / OBS TYPES") + hdr("  1 R05 -3", "GLONASS SLOT / FRQ #") +
                  hdr("  2024     1     2     3     4    5.0000000", "TIME OF FIRST OBS") + hdr("", "END OF HEADER");
  t += ep3(2024, 1, 2, 3, 4, "5.2500000", 0, 1) + "R05" + fld("22000000.000") + "\n";
  TempFile f("r305.obs", t);
  RinexObsReader rd(f.path());
  EXPECT_EQ(rd.header().timeSystem, TimeSystem::GLO);
  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  // GLONASS time = UTC + 3 h; GPST = UTC + 18 s in 2024: 03:04:05 GLO = 00:04:23 GPST.
  EXPECT_EQ(ep.time, gpst(2024, 1, 2, 0, 4, 23, 0.25));
  EXPECT_EQ(ep.satellites.at(0).glonassChannel, -3);
}
