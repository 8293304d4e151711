#include "gss/gnss/atmosphere.h"

#include <algorithm>
#include <cmath>

#include "gss/gnss/constants.h"
#include "gss/gnss/time.h"

namespace gss::gnss {

namespace {
constexpr double kSaastamoinenModelStd_m = 0.3;  // model error at zenith-ish geometry
constexpr double kBroadcastIonoErrorFactor = 0.5;  // Klobuchar removes ~50 % of the delay (RMS)
constexpr double kNoIonoModelStd_m = 5.0;
constexpr double kNightDelay_s = 5e-9;  // Klobuchar constant night-time vertical delay

double dayFraction_s(double t_s) {
  double t = std::fmod(t_s, 86400.0);
  return t < 0.0 ? t + 86400.0 : t;
}
double poly3(const std::array<double, 4>& c, double x) { return c[0] + x * (c[1] + x * (c[2] + x * c[3])); }
}  // namespace

StandardAtmosphere standardAtmosphere(double height_m, double rh) {
  const double h = std::max(height_m, 0.0);
  StandardAtmosphere a;
  a.pressure_hPa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  a.temperature_K = 15.0 - 6.5e-3 * h + 273.16;
  const double T = a.temperature_K;
  a.waterVapourPressure_hPa = 6.108 * rh * std::exp((17.15 * T - 4684.0) / (T - 38.45));
  return a;
}

double saastamoinenSlantDelay_m(const Geodetic& rx, double el_rad, double rh) {
  if (el_rad <= 0.0 || rx.height_m < -100.0 || rx.height_m > 1e4) return 0.0;
  const StandardAtmosphere a = standardAtmosphere(rx.height_m, rh);
  const double h = std::max(rx.height_m, 0.0);
  const double cosz = std::cos(kPi / 2.0 - el_rad);  // simple 1/cos(z) mapping
  const double dry = 0.0022768 * a.pressure_hPa / (1.0 - 0.00266 * std::cos(2.0 * rx.lat_rad) - 0.00028 * h / 1e3);
  const double wet = 0.002277 * (1255.0 / a.temperature_K + 0.05) * a.waterVapourPressure_hPa;
  return (dry + wet) / cosz;
}

double saastamoinenVariance_m2(double el_rad) {
  const double s = kSaastamoinenModelStd_m / (std::sin(el_rad) + 0.1);
  return s * s;
}

bool KlobucharCoefficients::isZero() const {
  for (int i = 0; i < 4; ++i)
    if (alpha[i] != 0.0 || beta[i] != 0.0) return false;
  return true;
}

double klobucharGpsL1Delay_m(const KlobucharCoefficients& k, const Geodetic& rx, const AzEl& azel, double gpsTow_s) {
  if (rx.height_m < -1e3 || azel.el_rad <= 0.0) return 0.0;
  // Angles in semicircles as the ICD states them.
  const double E = azel.el_rad / kPi;
  const double psi = 0.0137 / (E + 0.11) - 0.022;  // earth-centred angle user - pierce point
  const double phiI = std::clamp(rx.lat_rad / kPi + psi * std::cos(azel.az_rad), -0.416, 0.416);
  const double lamI = rx.lon_rad / kPi + psi * std::sin(azel.az_rad) / std::cos(phiI * kPi);
  const double phiM = phiI + 0.064 * std::cos((lamI - 1.617) * kPi);  // geomagnetic latitude
  const double t = dayFraction_s(4.32e4 * lamI + gpsTow_s);          // local time at the pierce point
  const double F = 1.0 + 16.0 * std::pow(0.53 - E, 3.0);               // obliquity factor
  const double amp = std::max(poly3(k.alpha, phiM), 0.0);
  const double per = std::max(poly3(k.beta, phiM), 72000.0);
  const double x = 2.0 * kPi * (t - 50400.0) / per;
  // The ICD cuts its 4th-order cosine series at |x| = 1.57, where it is still 0.023: a step of
  // 0.023 amp F (centimetres) that the rover's and the base's pierce points cross seconds apart, a
  // box in every between-receiver difference of simulated data. Continued to its zero (|x| =
  // 1.5925) the delay is continuous, and the ICD's for |x| < 1.57.
  const double series = 1.0 - x * x / 2.0 + x * x * x * x / 24.0;
  const double T_s = std::fabs(x) < 1.6 && series > 0.0 ? F * (kNightDelay_s + amp * series) : F * kNightDelay_s;
  return kSpeedOfLight_mps * T_s;
}

double klobucharBeidouB1IDelay_m(const KlobucharCoefficients& k, const Geodetic& rx, const AzEl& azel,
                                 double bdtSow_s) {
  if (rx.height_m < -1e3 || azel.el_rad <= 0.0) return 0.0;
  constexpr double R_km = 6378.0, h_km = 375.0;  // ICD earth radius and shell height
  const double ratioCosE = R_km / (R_km + h_km) * std::cos(azel.el_rad);
  const double psi = kPi / 2.0 - azel.el_rad - std::asin(ratioCosE);  // earth-centred angle [rad]
  const double sinPhiM = std::sin(rx.lat_rad) * std::cos(psi) + std::cos(rx.lat_rad) * std::sin(psi) * std::cos(azel.az_rad);
  const double phiM = std::asin(std::clamp(sinPhiM, -1.0, 1.0));
  const double lamM = rx.lon_rad + std::asin(std::clamp(std::sin(psi) * std::sin(azel.az_rad) / std::cos(phiM), -1.0, 1.0));
  const double t = dayFraction_s(bdtSow_s + lamM * 43200.0 / kPi);
  const double phiSc = std::fabs(phiM / kPi);
  const double A2 = std::max(poly3(k.alpha, phiSc), 0.0);
  const double A4 = std::clamp(poly3(k.beta, phiSc), 72000.0, 172800.0);
  const double Iz_s = std::fabs(t - 50400.0) < A4 / 4.0 ? kNightDelay_s + A2 * std::cos(2.0 * kPi * (t - 50400.0) / A4)
                                                         : kNightDelay_s;
  return kSpeedOfLight_mps * Iz_s / std::sqrt(1.0 - ratioCosE * ratioCosE);
}

BroadcastIonosphere::BroadcastIonosphere(const IonoParameters& p, bool useBeidouKlobuchar) {
  if (p.hasGpsKlobuchar) {
    gps_.alpha = p.gpsAlpha;
    gps_.beta = p.gpsBeta;
    hasGps_ = !gps_.isZero();
  }
  if (useBeidouKlobuchar && p.hasBeidouKlobuchar) {
    bds_.alpha = p.bdsAlpha;
    bds_.beta = p.bdsBeta;
    hasBds_ = !bds_.isZero();
  }
}

BroadcastIonosphere::Delay BroadcastIonosphere::delay(GnssSystem sys, double freq_Hz, const Geodetic& rx,
                                                      const AzEl& azel, const GpsTime& t) const {
  Delay d;
  if (freq_Hz <= 0.0) return d;
  if (sys == GnssSystem::BeiDou && hasBds_) {
    int week = 0;
    double sow = 0.0;
    gpstToBdt(t, week, sow);
    const double s = kFreqB1I_Hz / freq_Hz;
    d.delay_m = klobucharBeidouB1IDelay_m(bds_, rx, azel, sow) * s * s;
  } else if (hasGps_) {
    const double s = kFreqL1_Hz / freq_Hz;
    d.delay_m = klobucharGpsL1Delay_m(gps_, rx, azel, t.tow_s()) * s * s;
  } else {
    d.variance_m2 = kNoIonoModelStd_m * kNoIonoModelStd_m;
    return d;
  }
  const double sd = kBroadcastIonoErrorFactor * d.delay_m;
  d.variance_m2 = sd * sd;
  return d;
}

}  // namespace gss::gnss
