#pragma once
/** @file atmosphere.h
 *  Broadcast-grade atmosphere models for code positioning:
 *  - troposphere: Saastamoinen zenith delays with a standard atmosphere (pressure and temperature
 *    from the height, relative humidity 0.7), mapped to the slant with Saastamoinen's own simple
 *    mapping 1/cos(z) (z = zenith angle). This is the model RTKLIB's SPP uses; Niell is not used.
 *  - ionosphere: GPS Klobuchar (IS-GPS-200 20.3.3.5.2.5) and BeiDou Klobuchar (BDS-SIS-ICD-B1I
 *    5.2.4.7), giving the delay on GPS L1 resp. BeiDou B1I, scaled to another carrier by (f_ref/f)^2. */
#include <array>

#include "gss/gnss/ephemeris.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/satellite.h"

namespace gss::gnss {

/** Standard atmosphere at a height (the model Saastamoinen's formula is fed with). */
struct StandardAtmosphere {
  double pressure_hPa = 0;           ///< total pressure
  double temperature_K = 0;
  double waterVapourPressure_hPa = 0;  ///< partial pressure of water vapour
};
/** p = 1013.25 (1 - 2.2557e-5 h)^5.2568, T = 15 - 6.5e-3 h + 273.16, e = 6.108 RH exp((17.15 T - 4684)/(T - 38.45));
 *  heights below 0 read as 0. */
StandardAtmosphere standardAtmosphere(double height_m, double relativeHumidity = 0.7);

/** Slant tropospheric delay [m]: Saastamoinen hydrostatic 0.0022768 p / (1 - 0.00266 cos 2phi - 0.00028 h_km)
 *  plus wet 0.002277 (1255/T + 0.05) e, both divided by cos(z). 0 for el <= 0 or a receiver height outside
 *  [-100 m, 10 km] (where the standard atmosphere does not apply). */
double saastamoinenSlantDelay_m(const Geodetic& rx, double el_rad, double relativeHumidity = 0.7);
/** Variance [m^2] of the Saastamoinen model error: (0.3 m / (sin el + 0.1))^2. */
double saastamoinenVariance_m2(double el_rad);

/** Eight Klobuchar coefficients (alpha: s, s/semicircle, ...; beta: s, s/semicircle, ...). */
struct KlobucharCoefficients {
  std::array<double, 4> alpha{}, beta{};
  bool isZero() const;
};

/** GPS Klobuchar delay [m] on L1 (IS-GPS-200 20.3.3.5.2.5). `gpsTow_s` is the GPS time of week
 *  (only the time of day matters). 0 when el <= 0 or the receiver is far below the surface. */
double klobucharGpsL1Delay_m(const KlobucharCoefficients& k, const Geodetic& rx, const AzEl& azel, double gpsTow_s);
/** BeiDou Klobuchar delay [m] on B1I (BDS-SIS-ICD-B1I 5.2.4.7: pierce point at 375 km, geographic
 *  latitude, BDT time of day). */
double klobucharBeidouB1IDelay_m(const KlobucharCoefficients& k, const Geodetic& rx, const AzEl& azel, double bdtSow_s);

/** Chooses the broadcast ionosphere model per satellite system and scales it to the carrier. GPS
 *  Klobuchar serves every system except BeiDou when BeiDou's own coefficients are present (and
 *  enabled). Without any coefficients the delay is 0 with a 5 m standard deviation. */
class BroadcastIonosphere {
 public:
  BroadcastIonosphere() = default;
  explicit BroadcastIonosphere(const IonoParameters& p, bool useBeidouKlobuchar = true);

  struct Delay {
    double delay_m = 0;
    double variance_m2 = 0;
  };
  /** Slant delay on carrier `freq_Hz` of a `sys` signal at GPS time `t`. Variance (0.5 delay)^2
   *  (broadcast model error of about 50 %). */
  Delay delay(GnssSystem sys, double freq_Hz, const Geodetic& rx, const AzEl& azel, const GpsTime& t) const;
  bool hasModel() const { return hasGps_; }

 private:
  KlobucharCoefficients gps_, bds_;
  bool hasGps_ = false, hasBds_ = false;
};

}  // namespace gss::gnss
