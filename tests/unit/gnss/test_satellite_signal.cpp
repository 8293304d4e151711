#include <gtest/gtest.h>

#include "gss/gnss/constants.h"
#include "gss/gnss/satellite.h"
#include "gss/gnss/signal.h"

using namespace gss::gnss;

TEST(SatId, ParseAndPrint) {
  SatId s;
  ASSERT_TRUE(SatId::parse("G05", s));
  EXPECT_EQ(s, SatId(GnssSystem::GPS, 5));
  EXPECT_EQ(s.toString(), "G05");
  ASSERT_TRUE(SatId::parse(" 12", s));  // RINEX 2 GPS without letter
  EXPECT_EQ(s.toString(), "G12");
  ASSERT_TRUE(SatId::parse("R 3", s));
  EXPECT_EQ(s.toString(), "R03");
  ASSERT_TRUE(SatId::parse("C59", s));
  EXPECT_EQ(s.sys, GnssSystem::BeiDou);
  EXPECT_FALSE(SatId::parse("X01", s));
  EXPECT_FALSE(SatId::parse("G00", s));
  EXPECT_FALSE(SatId::parse("G9x", s));
  EXPECT_FALSE(SatId::parse("J11", s));  // QZSS J01..J10
  EXPECT_FALSE(SatId::parse("G  ", s));
}

TEST(SatId, DenseIndexIsABijection) {
  for (int i = 0; i < kMaxSatIndex; ++i) {
    const SatId s = SatId::fromDenseIndex(i);
    ASSERT_TRUE(s.valid()) << i;
    EXPECT_EQ(s.denseIndex(), i);
  }
}

TEST(SystemMask, Parse) {
  SystemMask m = 0;
  ASSERT_TRUE(parseSystemMask("G,E", m));
  EXPECT_EQ(m, systemBit(GnssSystem::GPS) | systemBit(GnssSystem::Galileo));
  EXPECT_EQ(systemMaskToString(m), "G,E");
  ASSERT_TRUE(parseSystemMask("grecj", m));
  EXPECT_EQ(systemMaskToString(m), "G,R,E,C,J");
  EXPECT_FALSE(parseSystemMask("G,Z", m));
  EXPECT_FALSE(parseSystemMask("", m));
}

TEST(SatelliteSet, ParseListsAndRejectsMalformedIds) {
  SatelliteSet set;
  ASSERT_TRUE(set.parse("G01 R05,E11  C30"));
  EXPECT_EQ(set.size(), 4u);
  EXPECT_TRUE(set.contains(SatId(GnssSystem::GPS, 1)));
  EXPECT_TRUE(set.contains(SatId(GnssSystem::GLONASS, 5)));
  EXPECT_TRUE(set.contains(SatId(GnssSystem::BeiDou, 30)));
  EXPECT_FALSE(set.contains(SatId(GnssSystem::GPS, 5)));
  EXPECT_FALSE(set.contains(SatId(GnssSystem::Galileo, 1)));
  EXPECT_EQ(set.toString(), "G01,R05,E11,C30");
  std::string bad;
  SatelliteSet kept = set;
  EXPECT_FALSE(kept.parse("G01 X07", &bad));
  EXPECT_EQ(bad, "X07");
  EXPECT_EQ(kept.size(), 4u);  // unchanged on failure
  EXPECT_FALSE(kept.parse("G1", &bad));
  EXPECT_FALSE(kept.parse("G99", &bad));
  ASSERT_TRUE(kept.parse(""));
  EXPECT_TRUE(kept.empty());
}

TEST(Signal, FrequenciesFromIcds) {
  EXPECT_DOUBLE_EQ(carrierFrequency_Hz(GnssSystem::GPS, '1'), 1575.42e6);
  EXPECT_DOUBLE_EQ(carrierFrequency_Hz(GnssSystem::GPS, '2'), 1227.60e6);
  EXPECT_DOUBLE_EQ(carrierFrequency_Hz(GnssSystem::Galileo, '7'), 1207.14e6);
  EXPECT_DOUBLE_EQ(carrierFrequency_Hz(GnssSystem::BeiDou, '2'), 1561.098e6);
  EXPECT_DOUBLE_EQ(carrierFrequency_Hz(GnssSystem::BeiDou, '6'), 1268.52e6);
  // GLONASS FDMA: G1 = 1602 + k*0.5625 MHz, G2 = 1246 + k*0.4375 MHz (ICD 5.1 table 2.2).
  EXPECT_DOUBLE_EQ(carrierFrequency_Hz(GnssSystem::GLONASS, '1', -7), 1598.0625e6);
  EXPECT_DOUBLE_EQ(carrierFrequency_Hz(GnssSystem::GLONASS, '2', 6), 1248.625e6);
  EXPECT_EQ(carrierFrequency_Hz(GnssSystem::GPS, '7'), 0.0);
  EXPECT_NEAR(carrierWavelength_m(GnssSystem::GPS, '1'), 0.19029367, 1e-8);
  EXPECT_NEAR(carrierWavelength_m(GnssSystem::GPS, '2'), 0.24421021, 1e-8);
  EXPECT_TRUE(isGlonassFdmaBand(GnssSystem::GLONASS, '2'));
  EXPECT_FALSE(isGlonassFdmaBand(GnssSystem::GLONASS, '3'));
  EXPECT_STREQ(bandName(GnssSystem::Galileo, '5'), "E5a");
}

TEST(Signal, Rinex2TypesMapToRinex3) {
  EXPECT_EQ(rinex2ToRinex3Type("C1", GnssSystem::GPS), "C1C");
  EXPECT_EQ(rinex2ToRinex3Type("P1", GnssSystem::GPS), "C1W");
  EXPECT_EQ(rinex2ToRinex3Type("P2", GnssSystem::GPS), "C2W");
  EXPECT_EQ(rinex2ToRinex3Type("L1", GnssSystem::GPS), "L1C");
  EXPECT_EQ(rinex2ToRinex3Type("L2", GnssSystem::GPS), "L2W");
  EXPECT_EQ(rinex2ToRinex3Type("S2", GnssSystem::GPS), "S2W");
  EXPECT_EQ(rinex2ToRinex3Type("P1", GnssSystem::GLONASS), "C1P");
  EXPECT_EQ(rinex2ToRinex3Type("T1", GnssSystem::GPS), "");
  EXPECT_EQ(normaliseBeidouBand('1', 3.01), '2');
  EXPECT_EQ(normaliseBeidouBand('1', 3.04), '1');
}
