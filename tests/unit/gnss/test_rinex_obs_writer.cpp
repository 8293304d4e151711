// RinexObsWriter: every shared observation file written as RINEX 3.04 and read back gives the same
// epochs (time, flag, clock, satellites, every value, LLI and SSI).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "gss/gnss/rinex_obs.h"
#include "gss/gnss/rinex_obs_writer.h"
#include "rinex_obs_test_util.h"
#include "test_paths.h"

using namespace gss::gnss;
using gss::test::fld;
using gss::test::hdr;
using gss::test::TempFile;

namespace {

std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("gss_obsw_" + std::to_string(::getpid()) + "_" + name)).string();
}

bool sameValue(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

std::vector<ObservationEpoch> readEpochs(RinexObsReader& rd) {
  std::vector<ObservationEpoch> all;
  ObservationEpoch ep;
  while (rd.next(ep)) all.push_back(ep);
  return all;
}

void expectSameEpochs(const std::vector<ObservationEpoch>& a, const std::vector<ObservationEpoch>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const ObservationEpoch& x = a[i];
    const ObservationEpoch& y = b[i];
    SCOPED_TRACE("epoch " + std::to_string(i) + " " + x.time.toString(7));
    ASSERT_EQ(x.time, y.time) << y.time.toString(9);
    ASSERT_EQ(x.flag, y.flag);
    ASSERT_TRUE(sameValue(x.receiverClockOffset_s, y.receiverClockOffset_s));
    ASSERT_EQ(x.satellites.size(), y.satellites.size());
    for (std::size_t s = 0; s < x.satellites.size(); ++s) {
      const SatelliteObservation& sx = x.satellites[s];
      const SatelliteObservation& sy = y.satellites[s];
      ASSERT_EQ(sx.sat, sy.sat);
      ASSERT_EQ(sx.numSignals, sy.numSignals) << sx.sat.toString();
      ASSERT_EQ(sx.glonassChannelKnown, sy.glonassChannelKnown);
      ASSERT_EQ(sx.glonassChannel, sy.glonassChannel);
      for (int k = 0; k < sx.numSignals; ++k) {
        const SignalObservation& ox = x.signals[sx.firstSignal + std::size_t(k)];
        const SignalObservation& oy = y.signals[sy.firstSignal + std::size_t(k)];
        const std::string where = sx.sat.toString() + " " + ox.code.toString();
        ASSERT_EQ(ox.code, oy.code) << where;
        ASSERT_TRUE(sameValue(ox.pseudorange_m, oy.pseudorange_m)) << where;
        ASSERT_TRUE(sameValue(ox.carrierPhase_cyc, oy.carrierPhase_cyc)) << where;
        ASSERT_TRUE(sameValue(ox.doppler_Hz, oy.doppler_Hz)) << where;
        ASSERT_TRUE(sameValue(ox.cn0_dBHz, oy.cn0_dBHz)) << where;
        ASSERT_EQ(ox.lli, oy.lli) << where;
        ASSERT_EQ(ox.ssi, oy.ssi) << where;
      }
    }
  }
}

std::vector<std::string> signalTypes(const std::vector<std::string>& types) {
  std::vector<std::string> out;
  for (const auto& t : types)
    if (t.size() == 3 && t[0] != 'X') out.push_back(t);
  return out;
}

void roundTrip(const std::string& path, const std::string& tmpName) {
  RinexObsReader rd(path);
  const std::vector<ObservationEpoch> original = readEpochs(rd);
  const std::string out = tempPath(tmpName);
  {
    RinexObsWriter w(out, rd.header());
    for (const auto& ep : original) w.write(ep);
    EXPECT_FALSE(std::filesystem::exists(out));  // still under the .tmp name
    w.close();
    EXPECT_EQ(w.epochsWritten(), original.size());
    EXPECT_EQ(w.valuesDropped(), 0u);
  }
  ASSERT_TRUE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".tmp"));
  RinexObsReader back(out);
  const RinexObsHeader& h0 = rd.header();
  const RinexObsHeader& h1 = back.header();
  EXPECT_DOUBLE_EQ(h1.version, 3.04);
  EXPECT_EQ(h1.satelliteSystem, h0.satelliteSystem);
  EXPECT_EQ(h1.markerName, h0.markerName);
  EXPECT_EQ(h1.receiverType, h0.receiverType);
  EXPECT_EQ(h1.antennaType, h0.antennaType);
  EXPECT_EQ(h1.approxPosition_m, h0.approxPosition_m);
  EXPECT_EQ(h1.antennaDeltaHen_m, h0.antennaDeltaHen_m);
  EXPECT_EQ(h1.interval_s, h0.interval_s);
  EXPECT_EQ(h1.leapSeconds, h0.leapSeconds);
  EXPECT_EQ(h1.glonassChannels, h0.glonassChannels);
  EXPECT_EQ(h1.comments, h0.comments);
  EXPECT_EQ(h1.phaseShifts.size(), h0.phaseShifts.size());
  for (int s = 0; s < kNumSystems; ++s) EXPECT_EQ(h1.obsTypes[std::size_t(s)], signalTypes(h0.obsTypes[std::size_t(s)])) << s;
  const std::vector<ObservationEpoch> again = readEpochs(back);
  EXPECT_EQ(back.warnings().total(), 0u) << back.warnings().summary();
  expectSameEpochs(original, again);
  std::remove(out.c_str());
}

}  // namespace

TEST(RinexObsWriter, SharedFilesRoundTripThroughRinex304) {
  const char* files[] = {"static-1m-nagoya-2024/rover.obs",
                         "static-1m-nagoya-2024/base.obs",
                         "static-5km-fujisawa-2021/SEPT078M1.21O",
                         "static-5km-fujisawa-2021/3034078M1.21O",
                         "kinematic-5km-fujisawa-2021/SEPT265G.21O",
                         "kinematic-5km-fujisawa-2021/3034265G.21O",
                         "static-3km-geonet-2005/07590920.05o",
                         "static-3km-geonet-2005/30400920.05o",
                         "sim-spirent-stuttgart-2023/Base-static_MO_Spirent.obs",
                         "sim-spirent-stuttgart-2023/Rover-dynamic_MO_Spirent.obs",
                         "sim-spirent-stuttgart-2023/Rover-static-2km-east_MO_Spirent.obs"};
  int n = 0;
  for (const char* f : files) {
    GSS_REQUIRE_DATASET(path, f);
    SCOPED_TRACE(f);
    roundTrip(path, "rt" + std::to_string(n++) + ".obs");
  }
}

TEST(RinexObsWriter, FlagsFractionsAndForeignTimeSystemRoundTrip) {
  // A GLONASS-time file with flags 1 and 6, fractional seconds and a clock offset: the writer
  // states GPS time, the GPST instants must come back identical.
  std::string t = hdr("     3.05           OBSERVATION DATA    R", "RINEX VERSION / TYPE") +
                  hdr("R    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES") + hdr("  1 R05 -3", "GLONASS SLOT / FRQ #") +
                  hdr("  2016    12    31    23    59   59.9999999     GLO", "TIME OF FIRST OBS") + hdr("", "END OF HEADER");
  t += "> 2016 12 31 23 59 59.9999999  0  1      -0.000000123456\n" + std::string("R05") + fld("22000000.001", ' ', '4') +
       fld("-117000000.123", '3', '5') + fld("-1234.125") + fld("41.000") + "\n";
  t += "> 2017 01 01 00 00 00.0000001  1  1\nR05" + fld("22000000.002") + "\n";
  t += "> 2017 01 01 00 00 00.0000001  6  1\nR05" + fld("") + fld("-117000000.000", '1') + "\n";
  TempFile f("glo.obs", t);
  RinexObsReader rd(f.path());
  const std::vector<ObservationEpoch> original = readEpochs(rd);
  ASSERT_EQ(original.size(), 3u);
  const std::string out = tempPath("glo_rt.obs");
  {
    RinexObsWriter w(out, rd.header());
    for (const auto& ep : original) w.write(ep);
    w.close();
  }
  RinexObsReader back(out);
  EXPECT_EQ(back.header().timeSystem, TimeSystem::GPS);
  EXPECT_EQ(back.header().glonassChannels.at(SatId(GnssSystem::GLONASS, 5)), -3);
  expectSameEpochs(original, readEpochs(back));
  // The first tag, 2016-12-31 23:59:59.9999999 GLO = 20:59:59.9999999 UTC, is 17 s later in GPST.
  EXPECT_EQ(original[0].time.wholeSeconds(), GpsTime::fromCalendar({2016, 12, 31, 21, 0, 16.0}).wholeSeconds());
  std::remove(out.c_str());
}

TEST(RinexObsWriter, WithoutCloseLeavesNoFile) {
  const std::string out = tempPath("abandoned.obs");
  {
    RinexObsHeader h;
    h.version = 3.04;
    h.obsTypes[0] = {"C1C", "L1C"};
    RinexObsWriter w(out, h);
    ObservationEpoch ep;
    ep.time = GpsTime::fromCalendar({2024, 1, 1, 0, 0, 0.0});
    w.write(ep);
    EXPECT_TRUE(std::filesystem::exists(out + ".tmp"));
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out + ".tmp"));
  EXPECT_THROW(RinexObsWriter("/nonexistent-dir/x.obs", RinexObsHeader{}), std::runtime_error);
}

TEST(RinexObsWriter, HeaderAndEpochLinesFollowRinex304Columns) {
  RinexObsHeader h;
  h.version = 3.04;
  h.satelliteSystem = 'G';
  h.markerName = "COLS";
  h.obsTypes[0] = {"C1C", "L1C", "D1C", "S1C", "C2W", "L2W", "D2W", "S2W", "C5Q", "L5Q", "D5Q", "S5Q", "C2L", "L2L"};
  h.hasTimeOfFirstObs = true;
  h.timeOfFirstObs = {2024, 6, 24, 8, 20, 0.5};
  const std::string out = tempPath("cols.obs");
  {
    RinexObsWriter w(out, h);
    ObservationEpoch ep;
    ep.time = GpsTime::fromSeconds(GpsTime::fromCalendar({2024, 6, 24, 8, 20, 0.0}).wholeSeconds(), 0.5);
    ep.receiverClockOffset_s = 1.25e-4;
    SignalObservation o;
    o.code = SignalCode{'1', 'C'};
    o.pseudorange_m = 20000000.123;
    o.carrierPhase_cyc = 105000000.456;
    o.lli = 1;
    o.ssi = 7;
    ep.signals.push_back(o);
    SatelliteObservation s;
    s.sat = SatId(GnssSystem::GPS, 5);
    s.numSignals = 1;
    ep.satellites.push_back(s);
    w.write(ep);
    w.close();
  }
  std::ifstream in(out);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_GE(lines.size(), 8u);
  EXPECT_EQ(lines[0], "     3.04           OBSERVATION DATA    G                   RINEX VERSION / TYPE");
  auto find = [&](const char* label) {
    for (const auto& l : lines)
      if (l.size() >= 61 && l.compare(60, std::strlen(label), label) == 0) return l;
    return std::string();
  };
  EXPECT_EQ(find("SYS / # / OBS TYPES"), "G   14 C1C L1C D1C S1C C2W L2W D2W S2W C5Q L5Q D5Q S5Q C2L  SYS / # / OBS TYPES ");
  EXPECT_EQ(find("TIME OF FIRST OBS"), "  2024     6    24     8    20    0.5000000     GPS         TIME OF FIRST OBS   ");
  EXPECT_EQ(lines[lines.size() - 2], "> 2024 06 24 08 20  0.5000000  0  1       0.000125000000");
  EXPECT_EQ(lines.back(), "G05  20000000.123 7 105000000.45617");  // SSI on every field, LLI on the phase
  std::remove(out.c_str());
}
