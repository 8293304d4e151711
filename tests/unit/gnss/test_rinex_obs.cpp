// RinexObsReader on the shared datasets: every file reads completely, values match the text.
#include <gtest/gtest.h>

#include <cmath>

#include "gss/gnss/rinex_obs.h"
#include "test_paths.h"

using namespace gss::gnss;

namespace {

struct FileSummary {
  std::size_t epochs = 0, satellites = 0, signals = 0;
  GpsTime first, last;
  bool strictlyIncreasing = true;
};

FileSummary readAll(RinexObsReader& rd) {
  FileSummary s;
  ObservationEpoch ep;
  while (rd.next(ep)) {
    if (s.epochs == 0) s.first = ep.time;
    else if (!(ep.time > s.last)) s.strictlyIncreasing = false;
    s.last = ep.time;
    ++s.epochs;
    s.satellites += ep.satellites.size();
    s.signals += ep.signals.size();
    for (const auto& sat : ep.satellites) EXPECT_GT(sat.numSignals, 0) << sat.sat.toString();
  }
  return s;
}

/** The instant y-mo-d h:mi:s + fraction, with the fraction exactly the given double (as the
 *  reader keeps "29.9960000" as 29 s + the double nearest 0.996). */
GpsTime gpst(int y, int mo, int d, int h, int mi, int s, double fraction = 0.0) {
  return GpsTime::fromSeconds(GpsTime::fromCalendar({y, mo, d, h, mi, double(s)}).wholeSeconds(), fraction);
}

const SignalObservation& signalOf(const ObservationEpoch& ep, const char* sat, const char* code) {
  SatId id;
  EXPECT_TRUE(SatId::parse(sat, id));
  const SatelliteObservation* s = ep.find(id);
  if (!s) throw std::runtime_error(std::string("satellite missing: ") + sat);
  const SignalObservation* o = ep.find(*s, SignalCode{code[0], code[1]});
  if (!o) throw std::runtime_error(std::string("signal missing: ") + sat + " " + code);
  return *o;
}

struct DatasetCase {
  const char* file;
  double version;
  std::size_t epochs;
  GpsTime first, last;
};

}  // namespace

TEST(RinexObsDatasets, EveryObservationFileReadsCompletely) {
  const DatasetCase cases[] = {
      {"static-1m-nagoya-2024/rover.obs", 3.04, 301, gpst(2024, 6, 24, 8, 20, 0), gpst(2024, 6, 24, 8, 25, 0)},
      {"static-1m-nagoya-2024/base.obs", 3.04, 301, gpst(2024, 6, 24, 8, 20, 0), gpst(2024, 6, 24, 8, 25, 0)},
      {"static-5km-fujisawa-2021/SEPT078M1.21O", 3.04, 60, gpst(2021, 3, 19, 12, 0, 0), gpst(2021, 3, 19, 12, 0, 59)},
      {"static-5km-fujisawa-2021/3034078M1.21O", 3.04, 60, gpst(2021, 3, 19, 12, 0, 0), gpst(2021, 3, 19, 12, 0, 59)},
      {"kinematic-5km-fujisawa-2021/SEPT265G.21O", 3.04, 360, gpst(2021, 9, 22, 6, 30, 0), gpst(2021, 9, 22, 6, 35, 59)},
      {"kinematic-5km-fujisawa-2021/3034265G.21O", 3.04, 360, gpst(2021, 9, 22, 6, 30, 0), gpst(2021, 9, 22, 6, 35, 59)},
      {"static-3km-geonet-2005/07590920.05o", 2.10, 120, gpst(2005, 4, 2, 0, 0, 0), gpst(2005, 4, 2, 0, 59, 30, 0.005)},
      {"static-3km-geonet-2005/30400920.05o", 2.10, 120, gpst(2005, 4, 2, 0, 0, 0), gpst(2005, 4, 2, 0, 59, 29, 0.996)},
      {"sim-spirent-stuttgart-2023/Base-static_MO_Spirent.obs", 3.04, 601, gpst(2023, 1, 8, 10, 0, 0), gpst(2023, 1, 8, 10, 10, 0)},
      {"sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs", 3.04, 601, gpst(2023, 1, 8, 10, 0, 0), gpst(2023, 1, 8, 10, 10, 0)},
      {"sim-spirent-stuttgart-2023/Rover-static-2km-east_MO_Spirent.obs", 3.04, 601, gpst(2023, 1, 8, 10, 0, 0), gpst(2023, 1, 8, 10, 10, 0)},
  };
  for (const auto& c : cases) {
    GSS_REQUIRE_DATASET(path, c.file);
    SCOPED_TRACE(c.file);
    RinexObsReader rd(path);
    EXPECT_DOUBLE_EQ(rd.header().version, c.version);
    const FileSummary s = readAll(rd);
    EXPECT_EQ(s.epochs, c.epochs);
    EXPECT_EQ(rd.epochsRead(), c.epochs);
    EXPECT_EQ(s.first, c.first) << s.first.toString(7);
    EXPECT_EQ(s.last, c.last) << s.last.toString(7);
    EXPECT_TRUE(s.strictlyIncreasing);
    EXPECT_EQ(rd.warnings().total(), 0u) << rd.warnings().summary();
    EXPECT_GT(s.satellites, 5 * s.epochs);
    EXPECT_GE(s.signals, s.satellites);
  }
}

TEST(RinexObsDatasets, Geonet2005FirstEpochMatchesText) {
  GSS_REQUIRE_DATASET(path, "static-3km-geonet-2005/07590920.05o");
  RinexObsReader rd(path);
  const RinexObsHeader& h = rd.header();
  EXPECT_EQ(h.satelliteSystem, 'G');
  EXPECT_EQ(h.markerName, "0759");
  EXPECT_EQ(h.receiverType, "TRIMBLE 5700");
  EXPECT_EQ(h.antennaType, "TRM29659.00");
  EXPECT_DOUBLE_EQ(h.interval_s, 30.0);
  EXPECT_TRUE(h.hasApproxPosition);
  EXPECT_DOUBLE_EQ(h.approxPosition_m.x(), -3976219.5082);
  EXPECT_DOUBLE_EQ(h.approxPosition_m.z(), 3652512.9849);
  EXPECT_EQ(h.rinex2ObsTypes, (std::vector<std::string>{"L1", "C1", "L2", "P2"}));
  // RINEX 2 GPS: L1/C1 are the C/A signal, L2/P2 the P(Y) (semi-codeless W) signal.
  EXPECT_EQ(h.obsTypes[int(GnssSystem::GPS)], (std::vector<std::string>{"L1C", "C1C", "L2W", "C2W"}));
  EXPECT_TRUE(h.obsTypes[int(GnssSystem::GLONASS)].empty());

  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.flag, EpochFlag::Ok);
  EXPECT_FALSE(hasValue(ep.receiverClockOffset_s));
  ASSERT_EQ(ep.satellites.size(), 8u);
  EXPECT_EQ(ep.satellites[0].sat, SatId(GnssSystem::GPS, 3));
  EXPECT_EQ(ep.satellites[7].sat, SatId(GnssSystem::GPS, 28));
  const SignalObservation& l1 = signalOf(ep, "G03", "1C");
  EXPECT_EQ(l1.carrierPhase_cyc, 55923622.160);
  EXPECT_EQ(l1.pseudorange_m, 24767686.375);
  EXPECT_EQ(l1.lli, 0);
  const SignalObservation& l2 = signalOf(ep, "G03", "2W");
  EXPECT_EQ(l2.carrierPhase_cyc, 43647388.242);
  EXPECT_EQ(l2.pseudorange_m, 24767684.822);
  EXPECT_EQ(l2.lli, 4);  // "43647388.2424": LLI 4 = anti-spoofing on
  EXPECT_EQ(l2.ssi, 0);
  EXPECT_EQ(signalOf(ep, "G07", "1C").carrierPhase_cyc, -691177.898);
  EXPECT_EQ(signalOf(ep, "G07", "2W").pseudorange_m, 24361930.599);
  EXPECT_FALSE(hasValue(l1.doppler_Hz));
}

TEST(RinexObsDatasets, Geonet2005MillisecondClockJumpsKeptExactly) {
  GSS_REQUIRE_DATASET(path, "static-3km-geonet-2005/07590920.05o");
  RinexObsReader rd(path);
  ObservationEpoch ep;
  std::vector<GpsTime> times;
  while (rd.next(ep)) times.push_back(ep.time);
  ASSERT_EQ(times.size(), 120u);
  const GpsTime start = gpst(2005, 4, 2, 0, 0, 0);
  // Epoch 19 is " 05  4  2  0  9 30.0010000" (file line 189): 570 s plus exactly the decimal 0.001.
  EXPECT_EQ(times[19].wholeSeconds(), start.wholeSeconds() + 570);
  EXPECT_EQ(times[19].fraction(), 0.001);
  EXPECT_EQ(times[20].fraction(), 0.001);
  EXPECT_EQ(times[119].wholeSeconds(), start.wholeSeconds() + 3570);
  EXPECT_EQ(times[119].fraction(), 0.005);
  // Every tag is the nominal 30 s grid plus a whole number of milliseconds.
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double offset_ms = (times[i] - (start + 30.0 * double(i))) * 1e3;
    EXPECT_NEAR(offset_ms, std::round(offset_ms), 1e-6) << i;
    EXPECT_LE(std::fabs(offset_ms), 10.0) << i;
  }
  // The file ends with a flag-4 event (blank date) carrying one COMMENT: applied, not delivered.
  ASSERT_FALSE(rd.header().comments.empty());
  EXPECT_EQ(rd.header().comments.back(), "RINEX FILE SPLICE; other post-header comments skipped");
}

TEST(RinexObsDatasets, Geonet2005SecondsBelowTheMinuteBoundary) {
  GSS_REQUIRE_DATASET(path, "static-3km-geonet-2005/30400920.05o");
  RinexObsReader rd(path);
  ObservationEpoch ep, last;
  while (rd.next(ep)) last = ep;
  // " 05  4  2  0 59 29.9960000  0  9G 1G 4G 7G11G19G20G23G24G28"
  EXPECT_EQ(last.time.wholeSeconds(), gpst(2005, 4, 2, 0, 59, 29).wholeSeconds());
  EXPECT_EQ(last.time.fraction(), 0.996);
  ASSERT_EQ(last.satellites.size(), 9u);
  EXPECT_EQ(last.satellites[8].sat, SatId(GnssSystem::GPS, 28));
  EXPECT_EQ(signalOf(last, "G28", "1C").carrierPhase_cyc, -41512015.594);
  EXPECT_EQ(signalOf(last, "G28", "2W").pseudorange_m, 19618888.636);
}

TEST(RinexObsDatasets, NagoyaHeaderAndMixedFirstEpoch) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/rover.obs");
  RinexObsReader rd(path);
  const RinexObsHeader& h = rd.header();
  EXPECT_EQ(h.satelliteSystem, 'M');
  EXPECT_EQ(h.programName, "sbf2rin-15.9.0");
  EXPECT_EQ(h.date, "20240624 104205 UTC");
  EXPECT_EQ(h.markerName, "SEPT");
  EXPECT_EQ(h.receiverNumber, "3604480");
  EXPECT_EQ(h.receiverType, "SEPT MOSAIC-X5");
  EXPECT_EQ(h.receiverVersion, "4.14.4");
  EXPECT_EQ(h.leapSeconds, 18);
  EXPECT_EQ(h.signalStrengthUnit, "DBHZ");
  EXPECT_DOUBLE_EQ(h.interval_s, 1.0);
  EXPECT_TRUE(h.hasTimeOfFirstObs);
  EXPECT_EQ(h.timeOfFirstObs.minute, 20);
  EXPECT_EQ(h.timeSystem, TimeSystem::GPS);
  // "G   17 X1  C1C ... S2L" + continuation "C5Q L5Q D5Q S5Q"
  const auto& g = h.obsTypes[int(GnssSystem::GPS)];
  ASSERT_EQ(g.size(), 17u);
  EXPECT_EQ(g[0], "X1");
  EXPECT_EQ(g[16], "S5Q");
  EXPECT_EQ(h.obsTypes[int(GnssSystem::BeiDou)][1], "C2I");
  // "  8 R01  1 R02 -4 R03  5 R11  0 R12 -1 R17  4 R18 -3 R24  2"
  ASSERT_EQ(h.glonassChannels.size(), 8u);
  EXPECT_EQ(h.glonassChannels.at(SatId(GnssSystem::GLONASS, 1)), 1);
  EXPECT_EQ(h.glonassChannels.at(SatId(GnssSystem::GLONASS, 2)), -4);
  EXPECT_EQ(h.glonassChannels.at(SatId(GnssSystem::GLONASS, 24)), 2);
  ASSERT_EQ(h.phaseShifts.size(), 15u);
  EXPECT_EQ(h.phaseShifts[2].obsType, "L2L");
  EXPECT_EQ(h.phaseShifts[2].sys, GnssSystem::GPS);
  EXPECT_EQ(h.comments.size(), 2u);
  EXPECT_GT(h.lines.size(), 40u);
  EXPECT_EQ(h.lines.front().substr(60, 20), "RINEX VERSION / TYPE");

  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.time, gpst(2024, 6, 24, 8, 20, 0));
  EXPECT_EQ(ep.satellites.size(), 57u);
  // "C01         9.000    36842422.530 7 191848164.08007       161.587 7        44.438 ..."
  const SignalObservation& b1 = signalOf(ep, "C01", "2I");
  EXPECT_EQ(b1.pseudorange_m, 36842422.530);
  EXPECT_EQ(b1.carrierPhase_cyc, 191848164.080);
  EXPECT_EQ(b1.doppler_Hz, 161.587);
  EXPECT_EQ(b1.cn0_dBHz, 44.438);
  EXPECT_EQ(b1.lli, 0);
  EXPECT_EQ(b1.ssi, 7);
  // The X1 (channel number) field is ignored: C01 has exactly B1I, B2I, B3I.
  const SatelliteObservation* c01 = ep.find(SatId(GnssSystem::BeiDou, 1));
  ASSERT_NE(c01, nullptr);
  EXPECT_EQ(c01->numSignals, 3);
  // "R01         8.000    21491449.492 7 114884091.44007    -1823.522 7        45.875 ..."
  const SatelliteObservation* r01 = ep.find(SatId(GnssSystem::GLONASS, 1));
  ASSERT_NE(r01, nullptr);
  EXPECT_TRUE(r01->glonassChannelKnown);
  EXPECT_EQ(r01->glonassChannel, 1);
  EXPECT_EQ(signalOf(ep, "R01", "1C").doppler_Hz, -1823.522);
  EXPECT_EQ(signalOf(ep, "R02", "2C").carrierPhase_cyc, 84425205.417);
  EXPECT_EQ(ep.find(SatId(GnssSystem::GLONASS, 2))->glonassChannel, -4);
  EXPECT_EQ(signalOf(ep, "J02", "5Q").carrierPhase_cyc, 148916499.452);
  EXPECT_EQ(signalOf(ep, "J02", "5Q").ssi, 6);
}

TEST(RinexObsDatasets, NagoyaBaseGlonassSlotContinuation) {
  GSS_REQUIRE_DATASET(path, "static-1m-nagoya-2024/base.obs");
  RinexObsReader rd(path);
  // "  9 R01  1 R02 -4 R03  5 R11  0 R12 -1 R13 -2 R17  4 R18 -3" + "    R24  2"
  const auto& ch = rd.header().glonassChannels;
  ASSERT_EQ(ch.size(), 9u);
  EXPECT_EQ(ch.at(SatId(GnssSystem::GLONASS, 13)), -2);
  EXPECT_EQ(ch.at(SatId(GnssSystem::GLONASS, 18)), -3);
  EXPECT_EQ(ch.at(SatId(GnssSystem::GLONASS, 24)), 2);
}

TEST(RinexObsDatasets, SpirentGalileoContinuationTypes) {
  GSS_REQUIRE_DATASET(path, "sim-spirent-stuttgart-2023/Base-static_MO_Spirent.obs");
  RinexObsReader rd(path);
  const auto& e = rd.header().obsTypes[int(GnssSystem::Galileo)];
  ASSERT_EQ(e.size(), 32u);  // "E   32 ..." over three lines
  EXPECT_EQ(e[13], "L5Q");
  EXPECT_EQ(e[31], "S8Q");
  EXPECT_DOUBLE_EQ(rd.header().approxPosition_m.y(), 671230.4766);
  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.receiverClockOffset_s, 0.0);
  EXPECT_EQ(ep.satellites.size(), 20u);
  // "G08  25065224.554 9 131718593.471 9     -1476.856 9        54.233 9  25065228.662 8 ..."
  const SignalObservation& g1 = signalOf(ep, "G08", "1C");
  EXPECT_EQ(g1.pseudorange_m, 25065224.554);
  EXPECT_EQ(g1.carrierPhase_cyc, 131718593.471);
  EXPECT_EQ(g1.doppler_Hz, -1476.856);
  EXPECT_EQ(g1.cn0_dBHz, 54.233);
  EXPECT_EQ(g1.ssi, 9);
  EXPECT_EQ(signalOf(ep, "G08", "2X").ssi, 8);
  EXPECT_EQ(signalOf(ep, "G08", "5I").carrierPhase_cyc, 98361272.349);
  const SatelliteObservation* e05 = ep.find(SatId(GnssSystem::Galileo, 5));
  ASSERT_NE(e05, nullptr);
  EXPECT_EQ(e05->numSignals, 8);  // 1B 1C 5I 5Q 7I 7Q 8I 8Q
  EXPECT_EQ(signalOf(ep, "E05", "8Q").cn0_dBHz, 60.846);
}

TEST(RinexObsDatasets, SeptentrioSignalWithoutPhaseTakesSsiFromCode) {
  GSS_REQUIRE_DATASET(path, "kinematic-5km-fujisawa-2021/SEPT265G.21O");
  RinexObsReader rd(path);
  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  // "E02  28187222.822 4                        25.625    28187226.047 5 ..." (E: C1C L1C S1C ...)
  const SignalObservation& e1 = signalOf(ep, "E02", "1C");
  EXPECT_EQ(e1.pseudorange_m, 28187222.822);
  EXPECT_FALSE(hasValue(e1.carrierPhase_cyc));
  EXPECT_EQ(e1.cn0_dBHz, 25.625);
  EXPECT_EQ(e1.ssi, 4);
  const SignalObservation& e8 = signalOf(ep, "E02", "8Q");
  EXPECT_EQ(e8.carrierPhase_cyc, 112055499.171);
  EXPECT_EQ(e8.lli, 0);
  EXPECT_EQ(e8.ssi, 5);
}

TEST(RinexObsDatasets, TrimbleFileWithoutSsiAndEmptyGlonassSlots) {
  GSS_REQUIRE_DATASET(path, "static-5km-fujisawa-2021/3034078M1.21O");
  RinexObsReader rd(path);
  EXPECT_TRUE(rd.header().glonassChannels.empty());  // "  0   GLONASS SLOT / FRQ #"
  EXPECT_TRUE(rd.header().programName.empty());
  EXPECT_EQ(rd.header().receiverType, "TRIMBLE NetR9");
  ASSERT_EQ(rd.header().phaseShifts.size(), 13u);
  EXPECT_DOUBLE_EQ(rd.header().phaseShifts[2].shift_cyc, -0.25);
  ObservationEpoch ep;
  ASSERT_TRUE(rd.next(ep));
  EXPECT_EQ(ep.satellites.size(), 24u);
  EXPECT_EQ(ep.satellites[0].sat, SatId(GnssSystem::GPS, 17));
  // "G17  20347196.273   106925326.951          50.000    20347196.129 ..." and no 5X values
  EXPECT_EQ(signalOf(ep, "G17", "1C").carrierPhase_cyc, 106925326.951);
  EXPECT_EQ(signalOf(ep, "G17", "1C").ssi, 0);
  EXPECT_EQ(signalOf(ep, "G17", "2X").carrierPhase_cyc, 83318418.589);
  EXPECT_EQ(ep.find(*ep.find(SatId(GnssSystem::GPS, 17)), SignalCode{'5', 'X'}), nullptr);
  EXPECT_EQ(signalOf(ep, "G03", "5X").pseudorange_m, 21928475.656);
}
