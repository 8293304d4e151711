#pragma once
// Hand-made GNSS objects with literal values, shared by the serialization tests and by the
// committed version-0 file (tests/data/obs/gnss_objects_v0.rawlog, written once from these).
// Never change a value here: the v0 file test compares the file with them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "gss/obs/CObservationGnssHeader.h"
#include "gss/obs/CObservationGnssNav.h"
#include "gss/obs/CObservationGnssRaw.h"

namespace gss::test {

using gss::gnss::GnssSystem;
using gss::gnss::SatId;

inline gss::gnss::SignalObservation makeSignal(char band, char attr, double c, double l, double d, double s, int lli, int ssi) {
  gss::gnss::SignalObservation g;
  g.code = {band, attr};
  g.pseudorange_m = c, g.carrierPhase_cyc = l, g.doppler_Hz = d, g.cn0_dBHz = s;
  g.lli = uint8_t(lli), g.ssi = uint8_t(ssi);
  return g;
}

/** A rover epoch at GPS week 2320, tow 116400.1234567 s (2024-06-24 08:20:00.1234567 GPST):
 *  G05 with L1C (all four values) and L2W (no Doppler, slip), R12 (channel -3) with 1C, and
 *  E30 with a code-only 5Q. */
inline gss::obs::CObservationGnssRaw makeRoverEpoch() {
  using gss::gnss::kNoValue;
  gss::obs::CObservationGnssRaw o;
  o.sensorLabel = "ROVER";
  o.setGpsTime(gss::gnss::GpsTime::fromSeconds(int64_t(2320) * 604800 + 116400, 0.1234567));
  o.epoch.flag = gss::gnss::EpochFlag::PowerFailure;
  o.epoch.receiverClockOffset_s = -1.25e-4;
  o.hasApproxPosition = true;
  o.approxPosition_m = {-3742547.8316, 3637893.5703, 3593149.8735};
  o.setAntennaDeltaHen({1.5, 0.02, -0.03});
  auto& e = o.epoch;
  e.signals.push_back(makeSignal('1', 'C', 21345678.123, 112233445.567, -1234.567, 45.25, 0, 7));
  e.signals.push_back(makeSignal('2', 'W', 21345680.456, 87456321.891, kNoValue, 38.5, 1, 6));
  e.signals.push_back(makeSignal('1', 'C', 19876543.21, 106012345.678, 2345.678, 50.0, 2, 8));
  e.signals.push_back(makeSignal('5', 'Q', 24681357.9, kNoValue, kNoValue, kNoValue, 0, 0));
  e.satellites.push_back({SatId(GnssSystem::GPS, 5), 0, 2, 0, false});
  e.satellites.push_back({SatId(GnssSystem::GLONASS, 12), 2, 1, -3, true});
  e.satellites.push_back({SatId(GnssSystem::Galileo, 30), 3, 1, 0, false});
  return o;
}

inline gss::obs::CObservationGnssNav makeNav() {
  gss::obs::CObservationGnssNav n;
  n.sensorLabel = "NAV";
  n.timestamp = gss::obs::gpstToMrptTimestamp(gss::gnss::GpsTime::fromWeekTow(2320, 116400));
  gss::gnss::KeplerEphemeris k;
  k.sat = SatId(GnssSystem::GPS, 5);
  k.toc = k.toe = gss::gnss::GpsTime::fromWeekTow(2320, 115200);
  k.transmissionTime = gss::gnss::GpsTime::fromWeekTow(2320, 108018);
  k.toeSow_s = 115200;
  k.af0_s = -3.1234e-4, k.af1_sps = -1.2e-11, k.iode = 77, k.iodc = 589;
  k.crs_m = -95.3125, k.deltaN_radps = 4.1e-9, k.m0_rad = 1.2345, k.e = 0.0061234, k.sqrtA_sqrtm = 5153.6543;
  k.omega0_rad = -2.1, k.i0_rad = 0.95, k.omega_rad = 0.75, k.omegaDot_radps = -8.1e-9, k.iDot_radps = 1.1e-10;
  k.tgd_s[0] = -1.1e-8, k.accuracy_m = 2.0, k.health = 0, k.fitInterval_h = 4;
  n.nav.kepler.push_back(k);
  k.sat = SatId(GnssSystem::Galileo, 30), k.message = gss::gnss::NavMessage::FNAV, k.dataSources = 258, k.health = 1;
  n.nav.kepler.push_back(k);
  gss::gnss::GlonassEphemeris g;
  g.sat = SatId(GnssSystem::GLONASS, 12);
  g.toe = gss::gnss::GpsTime::fromWeekTow(2320, 116118);
  g.frameTime = gss::gnss::GpsTime::fromWeekTow(2320, 115218);
  g.tauN_s = 1.2e-5, g.gammaN = 9.1e-13;
  g.pos_m = {12345678.9, -9876543.2, 19283746.5};
  g.vel_mps = {1234.5, 2345.6, -345.6};
  g.acc_mps2 = {1e-6, -2e-6, 3e-6};
  g.frequencyChannel = -3, g.health = 0, g.ageOfOperation_days = 2;
  n.nav.glonass.push_back(g);
  n.nav.iono.hasGpsKlobuchar = true;
  n.nav.iono.gpsAlpha = {1.1176e-08, -1.4901e-08, -5.9605e-08, 1.1921e-07};
  n.nav.iono.gpsBeta = {9.0112e+04, -1.1469e+05, -1.3107e+05, 7.2090e+05};
  n.nav.iono.hasGalileoNequick = true;
  n.nav.iono.galileoAi = {28.25, 0.1875, 0.0};
  n.nav.timeCorrections.push_back({"GPUT", -9.3132257462e-10, 8.881784197e-16, 2320, 61440});
  n.nav.leapSeconds = 18;
  return n;
}

inline gss::obs::CObservationGnssHeader makeHeader() {
  gss::obs::CObservationGnssHeader h;
  h.sensorLabel = "ROVER";
  h.timestamp = gss::obs::gpstToMrptTimestamp(gss::gnss::GpsTime::fromWeekTow(2320, 116400));
  auto& r = h.header;
  r.version = 3.04, r.satelliteSystem = 'M';
  r.programName = "sbf2rin-15.5", r.runBy = "tester", r.date = "20240624 083000 UTC";
  r.markerName = "NAGOYA_ROVER", r.markerNumber = "0001", r.markerType = "GEODETIC";
  r.observer = "obs", r.agency = "agency", r.receiverNumber = "3021", r.receiverType = "SEPT MOSAIC-X5";
  r.receiverVersion = "4.14.0", r.antennaNumber = "12", r.antennaType = "TRM59800.00     NONE";
  r.hasApproxPosition = true;
  r.approxPosition_m = {-3742547.8316, 3637893.5703, 3593149.8735};
  r.antennaDeltaHen_m = {1.5, 0.02, -0.03};
  r.obsTypes[int(GnssSystem::GPS)] = {"C1C", "L1C", "D1C", "S1C", "C2W", "L2W", "S2W"};
  r.obsTypes[int(GnssSystem::GLONASS)] = {"C1C", "L1C", "D1C", "S1C"};
  r.obsTypes[int(GnssSystem::Galileo)] = {"C5Q"};
  r.glonassChannels[SatId(GnssSystem::GLONASS, 12)] = -3;
  r.glonassChannels[SatId(GnssSystem::GLONASS, 1)] = 1;
  r.phaseShifts.push_back({GnssSystem::GPS, "L2W", 0.25, {SatId(GnssSystem::GPS, 5)}});
  r.interval_s = 1.0;
  r.hasTimeOfFirstObs = true;
  r.timeOfFirstObs = {2024, 6, 24, 8, 20, 0.1234567};
  r.timeSystem = gss::gnss::TimeSystem::GPS;
  r.leapSeconds = 18;
  r.signalStrengthUnit = "DBHZ";
  r.comments = {"hand-made header for tests"};
  return h;
}

/** Bitwise equality of doubles (NaN == NaN, -0 != +0): stored values must come back exactly. */
inline bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline void expectSameEpoch(const gss::gnss::ObservationEpoch& a, const gss::gnss::ObservationEpoch& b) {
  ASSERT_EQ(a.time, b.time);
  EXPECT_EQ(a.flag, b.flag);
  EXPECT_TRUE(sameBits(a.receiverClockOffset_s, b.receiverClockOffset_s));
  ASSERT_EQ(a.satellites.size(), b.satellites.size());
  ASSERT_EQ(a.signals.size(), b.signals.size());
  for (std::size_t i = 0; i < a.satellites.size(); ++i) {
    const auto &x = a.satellites[i], &y = b.satellites[i];
    EXPECT_EQ(x.sat, y.sat);
    EXPECT_EQ(x.firstSignal, y.firstSignal);
    EXPECT_EQ(x.numSignals, y.numSignals);
    EXPECT_EQ(x.glonassChannel, y.glonassChannel);
    EXPECT_EQ(x.glonassChannelKnown, y.glonassChannelKnown);
  }
  for (std::size_t i = 0; i < a.signals.size(); ++i) {
    const auto &x = a.signals[i], &y = b.signals[i];
    EXPECT_EQ(x.code, y.code);
    EXPECT_TRUE(sameBits(x.pseudorange_m, y.pseudorange_m)) << i;
    EXPECT_TRUE(sameBits(x.carrierPhase_cyc, y.carrierPhase_cyc)) << i;
    EXPECT_TRUE(sameBits(x.doppler_Hz, y.doppler_Hz)) << i;
    EXPECT_TRUE(sameBits(x.cn0_dBHz, y.cn0_dBHz)) << i;
    EXPECT_EQ(x.lli, y.lli);
    EXPECT_EQ(x.ssi, y.ssi);
  }
}

/** Every field of RinexObsHeader that we store (all but `lines`). */
inline void expectSameHeader(const gss::gnss::RinexObsHeader& a, const gss::gnss::RinexObsHeader& b) {
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.satelliteSystem, b.satelliteSystem);
  EXPECT_EQ(a.programName, b.programName);
  EXPECT_EQ(a.runBy, b.runBy);
  EXPECT_EQ(a.date, b.date);
  EXPECT_EQ(a.markerName, b.markerName);
  EXPECT_EQ(a.markerNumber, b.markerNumber);
  EXPECT_EQ(a.markerType, b.markerType);
  EXPECT_EQ(a.observer, b.observer);
  EXPECT_EQ(a.agency, b.agency);
  EXPECT_EQ(a.receiverNumber, b.receiverNumber);
  EXPECT_EQ(a.receiverType, b.receiverType);
  EXPECT_EQ(a.receiverVersion, b.receiverVersion);
  EXPECT_EQ(a.antennaNumber, b.antennaNumber);
  EXPECT_EQ(a.antennaType, b.antennaType);
  EXPECT_EQ(a.hasApproxPosition, b.hasApproxPosition);
  EXPECT_EQ(a.approxPosition_m, b.approxPosition_m);
  EXPECT_EQ(a.antennaDeltaHen_m, b.antennaDeltaHen_m);
  for (int i = 0; i < gss::gnss::kNumSystems; ++i) EXPECT_EQ(a.obsTypes[i], b.obsTypes[i]) << "system " << i;
  EXPECT_EQ(a.rinex2ObsTypes, b.rinex2ObsTypes);
  EXPECT_EQ(a.glonassChannels, b.glonassChannels);
  ASSERT_EQ(a.phaseShifts.size(), b.phaseShifts.size());
  for (std::size_t i = 0; i < a.phaseShifts.size(); ++i) {
    EXPECT_EQ(a.phaseShifts[i].sys, b.phaseShifts[i].sys);
    EXPECT_EQ(a.phaseShifts[i].obsType, b.phaseShifts[i].obsType);
    EXPECT_EQ(a.phaseShifts[i].shift_cyc, b.phaseShifts[i].shift_cyc);
    EXPECT_EQ(a.phaseShifts[i].sats, b.phaseShifts[i].sats);
  }
  EXPECT_EQ(a.interval_s, b.interval_s);
  EXPECT_EQ(a.hasTimeOfFirstObs, b.hasTimeOfFirstObs);
  EXPECT_EQ(a.timeOfFirstObs.year, b.timeOfFirstObs.year);
  EXPECT_EQ(a.timeOfFirstObs.month, b.timeOfFirstObs.month);
  EXPECT_EQ(a.timeOfFirstObs.day, b.timeOfFirstObs.day);
  EXPECT_EQ(a.timeOfFirstObs.hour, b.timeOfFirstObs.hour);
  EXPECT_EQ(a.timeOfFirstObs.minute, b.timeOfFirstObs.minute);
  EXPECT_EQ(a.timeOfFirstObs.second, b.timeOfFirstObs.second);
  EXPECT_EQ(a.timeSystem, b.timeSystem);
  EXPECT_EQ(a.leapSeconds, b.leapSeconds);
  EXPECT_EQ(a.signalStrengthUnit, b.signalStrengthUnit);
  EXPECT_EQ(a.comments, b.comments);
}

inline void expectSameKepler(const gss::gnss::KeplerEphemeris& a, const gss::gnss::KeplerEphemeris& b) {
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.message, b.message);
  EXPECT_EQ(a.toc, b.toc);
  EXPECT_EQ(a.toe, b.toe);
  EXPECT_EQ(a.transmissionTime, b.transmissionTime);
  const double* pa[] = {&a.toeSow_s, &a.af0_s, &a.af1_sps, &a.af2_sps2, &a.iode, &a.iodc, &a.crs_m, &a.crc_m, &a.cus_rad,
                        &a.cuc_rad, &a.cis_rad, &a.cic_rad, &a.deltaN_radps, &a.m0_rad, &a.e, &a.sqrtA_sqrtm,
                        &a.omega0_rad, &a.i0_rad, &a.omega_rad, &a.omegaDot_radps, &a.iDot_radps, &a.tgd_s[0],
                        &a.tgd_s[1], &a.accuracy_m, &a.fitInterval_h};
  const double* pb[] = {&b.toeSow_s, &b.af0_s, &b.af1_sps, &b.af2_sps2, &b.iode, &b.iodc, &b.crs_m, &b.crc_m, &b.cus_rad,
                        &b.cuc_rad, &b.cis_rad, &b.cic_rad, &b.deltaN_radps, &b.m0_rad, &b.e, &b.sqrtA_sqrtm,
                        &b.omega0_rad, &b.i0_rad, &b.omega_rad, &b.omegaDot_radps, &b.iDot_radps, &b.tgd_s[0],
                        &b.tgd_s[1], &b.accuracy_m, &b.fitInterval_h};
  for (std::size_t i = 0; i < std::size(pa); ++i) EXPECT_TRUE(sameBits(*pa[i], *pb[i])) << "field " << i;
  EXPECT_EQ(a.health, b.health);
  EXPECT_EQ(a.dataSources, b.dataSources);
}

inline void expectSameGlonass(const gss::gnss::GlonassEphemeris& a, const gss::gnss::GlonassEphemeris& b) {
  EXPECT_EQ(a.sat, b.sat);
  EXPECT_EQ(a.toe, b.toe);
  EXPECT_EQ(a.frameTime, b.frameTime);
  EXPECT_EQ(a.tauN_s, b.tauN_s);
  EXPECT_EQ(a.gammaN, b.gammaN);
  EXPECT_EQ(a.pos_m, b.pos_m);
  EXPECT_EQ(a.vel_mps, b.vel_mps);
  EXPECT_EQ(a.acc_mps2, b.acc_mps2);
  EXPECT_EQ(a.health, b.health);
  EXPECT_EQ(a.frequencyChannel, b.frequencyChannel);
  EXPECT_EQ(a.ageOfOperation_days, b.ageOfOperation_days);
}

inline void expectSameNav(const gss::gnss::NavigationData& a, const gss::gnss::NavigationData& b) {
  ASSERT_EQ(a.kepler.size(), b.kepler.size());
  for (std::size_t i = 0; i < a.kepler.size(); ++i) expectSameKepler(a.kepler[i], b.kepler[i]);
  ASSERT_EQ(a.glonass.size(), b.glonass.size());
  for (std::size_t i = 0; i < a.glonass.size(); ++i) expectSameGlonass(a.glonass[i], b.glonass[i]);
  EXPECT_EQ(a.iono.hasGpsKlobuchar, b.iono.hasGpsKlobuchar);
  EXPECT_EQ(a.iono.gpsAlpha, b.iono.gpsAlpha);
  EXPECT_EQ(a.iono.gpsBeta, b.iono.gpsBeta);
  EXPECT_EQ(a.iono.hasBeidouKlobuchar, b.iono.hasBeidouKlobuchar);
  EXPECT_EQ(a.iono.bdsAlpha, b.iono.bdsAlpha);
  EXPECT_EQ(a.iono.bdsBeta, b.iono.bdsBeta);
  EXPECT_EQ(a.iono.hasQzssKlobuchar, b.iono.hasQzssKlobuchar);
  EXPECT_EQ(a.iono.qzsAlpha, b.iono.qzsAlpha);
  EXPECT_EQ(a.iono.hasGalileoNequick, b.iono.hasGalileoNequick);
  EXPECT_EQ(a.iono.galileoAi, b.iono.galileoAi);
  ASSERT_EQ(a.timeCorrections.size(), b.timeCorrections.size());
  for (std::size_t i = 0; i < a.timeCorrections.size(); ++i) {
    EXPECT_EQ(a.timeCorrections[i].type, b.timeCorrections[i].type);
    EXPECT_EQ(a.timeCorrections[i].a0_s, b.timeCorrections[i].a0_s);
    EXPECT_EQ(a.timeCorrections[i].a1_sps, b.timeCorrections[i].a1_sps);
    EXPECT_EQ(a.timeCorrections[i].refWeek, b.timeCorrections[i].refWeek);
    EXPECT_EQ(a.timeCorrections[i].refTow_s, b.timeCorrections[i].refTow_s);
  }
  EXPECT_EQ(a.leapSeconds, b.leapSeconds);
}

}  // namespace gss::test
