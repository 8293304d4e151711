#pragma once
/** @file ephemeris.h
 *  Broadcast ephemerides (as read from RINEX navigation files), the ephemeris store that chooses
 *  one by validity and health, and satellite position/velocity/clock at an instant. */
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/error.h"
#include "gss/gnss/satellite.h"
#include "gss/gnss/time.h"

namespace gss::gnss {

/** Navigation message kinds (RINEX 4 names; RINEX 2/3 records are LNAV, INAV/FNAV by data source,
 *  D1/D2 by BeiDou PRN, FDMA). */
enum class NavMessage : uint8_t { LNAV, CNAV, CNV2, INAV, FNAV, D1, D2, FDMA, Unknown };

/** Keplerian broadcast ephemeris (GPS, QZSS, Galileo, BeiDou). Angles in rad, rates in rad/s. All
 *  times converted to GPST (BeiDou toe/toc too). */
struct KeplerEphemeris {
  SatId sat;
  NavMessage message = NavMessage::LNAV;
  GpsTime toc, toe, transmissionTime;
  double toeSow_s = 0;  ///< toe as broadcast: seconds of the system's own week (BDT for BeiDou); enters Omega
  double af0_s = 0, af1_sps = 0, af2_sps2 = 0;
  double iode = 0, iodc = 0;  ///< GPS IODE/IODC, Galileo IODnav, BeiDou AODE/AODC
  double crs_m = 0, crc_m = 0, cus_rad = 0, cuc_rad = 0, cis_rad = 0, cic_rad = 0;
  double deltaN_radps = 0, m0_rad = 0, e = 0, sqrtA_sqrtm = 0;
  double omega0_rad = 0, i0_rad = 0, omega_rad = 0, omegaDot_radps = 0, iDot_radps = 0;
  double tgd_s[2] = {0, 0};  ///< GPS TGD (, -); Galileo BGD E5a/E1, E5b/E1; BeiDou TGD1, TGD2
  double accuracy_m = 0;     ///< URA / SISA [m] as written in RINEX; 0 when unknown or "no prediction"
  int health = 0;            ///< raw health word/bits (Galileo: E1B/E5a/E5b DVS+HS bits 0..8)
  int dataSources = 0;       ///< Galileo data-source word; GPS codes on L2
  double fitInterval_h = 0;  ///< GPS fit interval (0: 4 h)
};

/** GLONASS FDMA broadcast ephemeris, PZ-90 state vector at toe (converted to GPST). */
struct GlonassEphemeris {
  SatId sat;
  GpsTime toe, frameTime;
  double tauN_s = 0;   ///< RINEX "SV clock bias" = -TauN: clock = tauN_s + gammaN (t - toe)
  double gammaN = 0;   ///< relative frequency bias
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero(), vel_mps = Eigen::Vector3d::Zero(), acc_mps2 = Eigen::Vector3d::Zero();
  int health = 0;      ///< RINEX health (0 = OK)
  int frequencyChannel = 0;
  int ageOfOperation_days = 0;
};

/** Ionosphere and time-system parameters from navigation headers/records. */
struct IonoParameters {
  bool hasGpsKlobuchar = false;
  std::array<double, 4> gpsAlpha{}, gpsBeta{};
  bool hasBeidouKlobuchar = false;
  std::array<double, 4> bdsAlpha{}, bdsBeta{};
  bool hasQzssKlobuchar = false;
  std::array<double, 4> qzsAlpha{}, qzsBeta{};
  bool hasGalileoNequick = false;
  std::array<double, 3> galileoAi{};
};

/** `TIME SYSTEM CORR` / RINEX 4 STO: a0 + a1 (t - tref) between two time systems. */
struct TimeSystemCorrection {
  std::string type;  ///< "GPUT", "GAGP", "BDUT", ...
  double a0_s = 0, a1_sps = 0;
  int refWeek = 0;
  double refTow_s = 0;
};

/** Everything read from one or more navigation files. */
struct NavigationData {
  std::vector<KeplerEphemeris> kepler;
  std::vector<GlonassEphemeris> glonass;
  IonoParameters iono;
  std::vector<TimeSystemCorrection> timeCorrections;
  int leapSeconds = -1;
  WarningCounter warnings;
};

/** Satellite state at an instant, ECEF (of that same instant), with the clock. */
struct SatelliteState {
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();
  double clockBias_s = 0;    ///< includes the relativistic correction; excludes group delay
  double clockDrift_sps = 0;
  double accuracy_m = 0;
  bool healthy = true;
};

}  // namespace gss::gnss
