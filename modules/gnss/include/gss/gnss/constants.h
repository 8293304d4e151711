#pragma once
/** @file constants.h
 *  Physical and ICD constants shared by every GNSS model. Values as defined by each
 *  system's interface control document; units in the name. */

namespace gss::gnss {

constexpr double kSpeedOfLight_mps = 299792458.0;  ///< exact (IS-GPS-200)
constexpr double kPi = 3.1415926535898;            ///< the ICDs' pi (IS-GPS-200 20.3.3.4.3)

// Earth gravitational constants GM [m^3/s^2]
constexpr double kGmGps = 3.986005e14;      ///< WGS-84, IS-GPS-200
constexpr double kGmGalileo = 3.986004418e14;  ///< Galileo OS SIS ICD
constexpr double kGmBeidou = 3.986004418e14;   ///< CGCS2000, BDS-SIS-ICD
constexpr double kGmGlonass = 3.9860044e14;    ///< PZ-90, GLONASS ICD 5.1

// Earth rotation rates [rad/s]
constexpr double kOmegaEarthGps_radps = 7.2921151467e-5;
constexpr double kOmegaEarthGalileo_radps = 7.2921151467e-5;
constexpr double kOmegaEarthBeidou_radps = 7.292115e-5;
constexpr double kOmegaEarthGlonass_radps = 7.292115e-5;

// GLONASS PZ-90 extra terms
constexpr double kGlonassJ2 = 1.0826257e-3;
constexpr double kGlonassEarthRadius_m = 6378136.0;

// WGS-84 ellipsoid
constexpr double kWgs84A_m = 6378137.0;
constexpr double kWgs84F = 1.0 / 298.257223563;

// Relativistic clock correction constant F = -2 sqrt(GM)/c^2 [s/sqrt(m)] (IS-GPS-200 20.3.3.3.3.1)
constexpr double kRelativisticF_GPS = -4.442807633e-10;

// Carrier frequencies [Hz]
constexpr double kFreqL1_Hz = 1575.42e6;   ///< GPS L1, Galileo E1, QZSS L1, BeiDou B1C
constexpr double kFreqL2_Hz = 1227.60e6;   ///< GPS/QZSS L2
constexpr double kFreqL5_Hz = 1176.45e6;   ///< GPS/QZSS L5, Galileo E5a, BeiDou B2a
constexpr double kFreqE6_Hz = 1278.75e6;   ///< Galileo E6, QZSS L6
constexpr double kFreqE5b_Hz = 1207.14e6;  ///< Galileo E5b, BeiDou B2I/B2b
constexpr double kFreqE5_Hz = 1191.795e6;  ///< Galileo E5 AltBOC, BeiDou B2a+b
constexpr double kFreqB1I_Hz = 1561.098e6; ///< BeiDou B1I
constexpr double kFreqB3_Hz = 1268.52e6;   ///< BeiDou B3I
constexpr double kFreqGloG1_Hz = 1602.0e6; ///< GLONASS G1 centre, + k * 0.5625 MHz
constexpr double kFreqGloG1Step_Hz = 0.5625e6;
constexpr double kFreqGloG2_Hz = 1246.0e6; ///< GLONASS G2 centre, + k * 0.4375 MHz
constexpr double kFreqGloG2Step_Hz = 0.4375e6;
constexpr double kFreqGloG3_Hz = 1202.025e6;  ///< GLONASS G3 (CDMA)
constexpr double kFreqGloG1a_Hz = 1600.995e6; ///< GLONASS G1a (CDMA)
constexpr double kFreqGloG2a_Hz = 1248.06e6;  ///< GLONASS G2a (CDMA)

constexpr double kDegToRad = kPi / 180.0;
constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace gss::gnss
