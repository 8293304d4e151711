#include <gtest/gtest.h>

#include <cmath>

#include "gss/gnss/atmosphere.h"
#include "gss/gnss/constants.h"
#include "gss/gnss/time.h"

using namespace gss::gnss;

namespace {
Geodetic geodeticDeg(double latDeg, double lonDeg, double h) { return {latDeg * kDegToRad, lonDeg * kDegToRad, h}; }
AzEl azElDeg(double azDeg, double elDeg) { return {azDeg * kDegToRad, elDeg * kDegToRad}; }
// Coefficients of the textbook Klobuchar example (lat 40 N, lon 100 W, az 210, el 20, t = 593100 s).
KlobucharCoefficients textbookCoefficients() {
  KlobucharCoefficients k;
  k.alpha = {3.82e-8, 1.49e-8, -1.79e-7, 0.0};
  k.beta = {1.43e5, 0.0, -3.28e5, 1.13e5};
  return k;
}
}  // namespace

TEST(StandardAtmosphere, SeaLevelValues) {
  const StandardAtmosphere a = standardAtmosphere(0.0);
  EXPECT_DOUBLE_EQ(a.pressure_hPa, 1013.25);
  EXPECT_DOUBLE_EQ(a.temperature_K, 288.16);
  // e = 6.108 * 0.7 * exp((17.15 T - 4684) / (T - 38.45)), evaluated by hand: 12.0119 hPa.
  EXPECT_NEAR(a.waterVapourPressure_hPa, 12.0119, 1e-4);
  // Below the ellipsoid the model reads as sea level.
  EXPECT_DOUBLE_EQ(standardAtmosphere(-50.0).pressure_hPa, 1013.25);
}

TEST(Saastamoinen, ZenithDelayAtSeaLevelIsAboutTwoPointFourMetres) {
  // Hydrostatic 0.0022768 * 1013.25 / (1 - 0.00266 cos 90deg) = 2.30697 m; wet 0.12049 m (hand-evaluated).
  const double zenith = saastamoinenSlantDelay_m(geodeticDeg(45.0, 10.0, 0.0), kPi / 2.0);
  EXPECT_NEAR(zenith, 2.30697 + 0.12049, 1e-4);
}

TEST(Saastamoinen, SlantDelayUsesOneOverCosZenith) {
  // h = 1000 m, lat 35 deg: dry 2.04867 m, wet 0.08011 m; at el = 30 deg the mapping is 1/cos(60) = 2.
  const Geodetic rx = geodeticDeg(35.0, 137.0, 1000.0);
  EXPECT_NEAR(saastamoinenSlantDelay_m(rx, 30.0 * kDegToRad), 4.25755, 1e-4);
  EXPECT_NEAR(saastamoinenSlantDelay_m(rx, 30.0 * kDegToRad), 2.0 * saastamoinenSlantDelay_m(rx, kPi / 2.0), 1e-9);
}

TEST(Saastamoinen, OutsideTheModelDomainGivesZero) {
  EXPECT_EQ(saastamoinenSlantDelay_m(geodeticDeg(35, 137, 0), 0.0), 0.0);
  EXPECT_EQ(saastamoinenSlantDelay_m(geodeticDeg(35, 137, 0), -0.1), 0.0);
  EXPECT_EQ(saastamoinenSlantDelay_m(geodeticDeg(35, 137, -6.4e6), 1.0), 0.0);
  EXPECT_EQ(saastamoinenSlantDelay_m(geodeticDeg(35, 137, 2e4), 1.0), 0.0);
}

TEST(Saastamoinen, ModelVariance) {
  EXPECT_NEAR(saastamoinenVariance_m2(kPi / 2.0), std::pow(0.3 / 1.1, 2), 1e-12);
  EXPECT_NEAR(saastamoinenVariance_m2(30.0 * kDegToRad), std::pow(0.3 / 0.6, 2), 1e-12);
}

TEST(KlobucharGps, TextbookExample) {
  // Published worked example of the IS-GPS-200 algorithm: T_iono = 7.9335e-8 s = 23.784 m.
  const double d = klobucharGpsL1Delay_m(textbookCoefficients(), geodeticDeg(40.0, -100.0, 0.0), azElDeg(210.0, 20.0),
                                         593100.0);
  EXPECT_NEAR(d, 23.7841, 1e-3);
}

TEST(KlobucharGps, NagoyaBroadcastCoefficientsHandEvaluated) {
  // GPSA/GPSB of static-1m-nagoya-2024/base.nav; afternoon geometry evaluated step by step:
  // psi = 0.0160556, phi_i = 0.1864167, lambda_i = 0.7777961, phi_m = 0.1304103, t = 81600.79 s,
  // F = 1.351232, AMP = 1.93813e-8 s, PER = 146461.3 s, x = 1.33851 (< 1.57: day-time cosine) -> 3.89353 m.
  KlobucharCoefficients k;
  k.alpha = {1.8626E-08, 2.2352E-08, -1.1921E-07, -5.9605E-08};
  k.beta = {1.2902E+05, 1.6384E+05, -1.9661E+05, -2.6214E+05};
  const double d = klobucharGpsL1Delay_m(k, geodeticDeg(35.0, 137.0, 50.0), azElDeg(120.0, 45.0), 116400.0 + 18000.0);
  EXPECT_NEAR(d, 3.893532, 1e-5);
}

TEST(KlobucharGps, NightTimeIsFiveNanosecondsTimesObliquity) {
  // At zenith F = 1 + 16 (0.53 - 0.5)^3; at local midnight only the 5 ns constant remains.
  const Geodetic rx = geodeticDeg(0.0, 0.0, 0.0);
  const double F = 1.0 + 16.0 * std::pow(0.03, 3);
  // local time at the pierce point = 43200 * lambda_i + t ~ t at lon 0: choose t = 0 (midnight).
  const double d = klobucharGpsL1Delay_m(textbookCoefficients(), rx, azElDeg(0.0, 90.0), 0.0);
  EXPECT_NEAR(d, kSpeedOfLight_mps * 5e-9 * F, 1e-9);
}

TEST(KlobucharGps, ContinuousWhereTheIcdCutsItsSeries) {
  // The ICD switches to the night constant at |x| = 1.57 where its cosine series is still 0.023: a
  // step of 0.023 amp F. Stepping the time through that local time, the delay changes smoothly
  // (the largest 1 s change stays below 1 mm while the ICD's cut would jump by centimetres).
  const Geodetic rx = geodeticDeg(0.0, 0.0, 0.0);
  KlobucharCoefficients k;
  k.alpha = {4.0e-8, 0.0, 0.0, 0.0};
  k.beta = {1.0e5, 0.0, 0.0, 0.0};  // x = 2 pi (t - 50400) / 1e5: |x| = 1.57 at t = 50400 +- 24987 s
  double previous = klobucharGpsL1Delay_m(k, rx, azElDeg(0.0, 90.0), 74000.0), maxStep = 0.0;
  for (double t = 74001.0; t <= 76000.0; t += 1.0) {
    const double d = klobucharGpsL1Delay_m(k, rx, azElDeg(0.0, 90.0), t);
    maxStep = std::max(maxStep, std::fabs(d - previous));
    previous = d;
  }
  EXPECT_LT(maxStep, 1e-3);
  EXPECT_NEAR(previous, kSpeedOfLight_mps * 5e-9 * (1.0 + 16.0 * std::pow(0.03, 3)), 1e-9);  // night constant
}

TEST(KlobucharGps, NoDelayBelowHorizonOrAtEarthCentre) {
  EXPECT_EQ(klobucharGpsL1Delay_m(textbookCoefficients(), geodeticDeg(40, -100, 0), azElDeg(210, -1), 593100.0), 0.0);
  EXPECT_EQ(klobucharGpsL1Delay_m(textbookCoefficients(), geodeticDeg(0, 0, -6.3e6), azElDeg(0, 90), 0.0), 0.0);
}

TEST(KlobucharBeidou, ZenithAtLocalAfternoonPeak) {
  // At zenith the pierce point is the user (psi = 0) and the slant factor is 1; at local time
  // 14:00 (t = 50400 s) the cosine is 1: I = 5 ns + A2, A2 = sum alpha_n |phi/pi|^n.
  KlobucharCoefficients k;
  k.alpha = {2.0e-8, 1.0e-8, -5.0e-8, 0.0};
  k.beta = {1.0e5, 0.0, 0.0, 0.0};
  const double lat = 30.0, lonDeg = 90.0;  // local time = sow + lon * 43200 / pi(=180 deg)
  const double sow = 50400.0 - lonDeg / 180.0 * 43200.0;
  const double phi = lat / 180.0;
  const double A2 = 2.0e-8 + 1.0e-8 * phi - 5.0e-8 * phi * phi;
  const double d = klobucharBeidouB1IDelay_m(k, geodeticDeg(lat, lonDeg, 0.0), azElDeg(0.0, 90.0), sow);
  EXPECT_NEAR(d, kSpeedOfLight_mps * (5e-9 + A2), 1e-6);
  // Outside |t - 50400| < A4/4 (25000 s) only the night constant remains.
  const double night = klobucharBeidouB1IDelay_m(k, geodeticDeg(lat, lonDeg, 0.0), azElDeg(0.0, 90.0), sow + 30000.0);
  EXPECT_NEAR(night, kSpeedOfLight_mps * 5e-9, 1e-6);
}

TEST(KlobucharBeidou, SlantFactorAtLowElevation) {
  // With a constant vertical delay (night), the slant factor is 1/sqrt(1 - (R/(R+h) cos E)^2).
  KlobucharCoefficients k;
  k.beta = {1.0e5, 0.0, 0.0, 0.0};
  const double E = 10.0 * kDegToRad;
  const double r = 6378.0 / (6378.0 + 375.0) * std::cos(E);
  const double d = klobucharBeidouB1IDelay_m(k, geodeticDeg(30, 110, 0), {1.0, E}, 0.0);
  EXPECT_NEAR(d, kSpeedOfLight_mps * 5e-9 / std::sqrt(1.0 - r * r), 1e-6);
}

TEST(BroadcastIonosphere, ScalesWithFrequencySquaredAndPicksBeidouModel) {
  IonoParameters p;
  p.hasGpsKlobuchar = true;
  p.gpsAlpha = textbookCoefficients().alpha;
  p.gpsBeta = textbookCoefficients().beta;
  const BroadcastIonosphere iono(p);
  const Geodetic rx = geodeticDeg(40.0, -100.0, 0.0);
  const AzEl ae = azElDeg(210.0, 20.0);
  const GpsTime t = GpsTime::fromWeekTow(2000, 593100.0);
  const auto l1 = iono.delay(GnssSystem::GPS, kFreqL1_Hz, rx, ae, t);
  const auto l2 = iono.delay(GnssSystem::GPS, kFreqL2_Hz, rx, ae, t);
  EXPECT_NEAR(l1.delay_m, 23.7841, 1e-3);
  EXPECT_NEAR(l2.delay_m, l1.delay_m * std::pow(1575.42 / 1227.60, 2), 1e-9);
  EXPECT_NEAR(l1.variance_m2, std::pow(0.5 * l1.delay_m, 2), 1e-9);
  // Without BeiDou coefficients BeiDou falls back to GPS Klobuchar scaled to B1I.
  const auto b1 = iono.delay(GnssSystem::BeiDou, kFreqB1I_Hz, rx, ae, t);
  EXPECT_NEAR(b1.delay_m, l1.delay_m * std::pow(1575.42 / 1561.098, 2), 1e-9);
  // With them, BeiDou uses its own model (a different value), GPS is unchanged.
  p.hasBeidouKlobuchar = true;
  p.bdsAlpha = {1.0e-8, 0.0, 0.0, 0.0};
  p.bdsBeta = {1.0e5, 0.0, 0.0, 0.0};
  const BroadcastIonosphere both(p);
  const auto b1own = both.delay(GnssSystem::BeiDou, kFreqB1I_Hz, rx, ae, t);
  int bdtWeek = 0;
  double sow = 0.0;
  gpstToBdt(t, bdtWeek, sow);
  KlobucharCoefficients kb;
  kb.alpha = p.bdsAlpha;
  kb.beta = p.bdsBeta;
  EXPECT_NEAR(b1own.delay_m, klobucharBeidouB1IDelay_m(kb, rx, ae, sow), 1e-9);
  EXPECT_GT(std::fabs(b1own.delay_m - b1.delay_m), 0.1);
  EXPECT_NEAR(both.delay(GnssSystem::GPS, kFreqL1_Hz, rx, ae, t).delay_m, l1.delay_m, 1e-12);
  // And the option to ignore them.
  const BroadcastIonosphere gpsOnly(p, /*useBeidouKlobuchar=*/false);
  EXPECT_NEAR(gpsOnly.delay(GnssSystem::BeiDou, kFreqB1I_Hz, rx, ae, t).delay_m, b1.delay_m, 1e-12);
}

TEST(BroadcastIonosphere, WithoutCoefficientsNoCorrectionButLargeVariance) {
  const BroadcastIonosphere none{IonoParameters{}};
  const auto d = none.delay(GnssSystem::GPS, kFreqL1_Hz, geodeticDeg(0, 0, 0), azElDeg(0, 45), GpsTime());
  EXPECT_EQ(d.delay_m, 0.0);
  EXPECT_DOUBLE_EQ(d.variance_m2, 25.0);
}
