// Keplerian broadcast orbits: IS-GPS-200 table 20-IV (GPS, QZSS), Galileo OS SIS ICD 5.1.1 and
// BDS-SIS-ICD 5.2.4.12 (same elements, own GM/omega_e; BeiDou GEO with an extra rotation).
#include <cmath>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/orbit.h"

namespace gss::gnss {

double gravitationalConstant_m3ps2(GnssSystem sys) {
  switch (sys) {
    case GnssSystem::Galileo: return kGmGalileo;
    case GnssSystem::BeiDou: return kGmBeidou;
    case GnssSystem::GLONASS: return kGmGlonass;
    default: return kGmGps;  // GPS, QZSS (IS-QZSS-PNT uses the GPS value), SBAS, IRNSS
  }
}

double relativisticF(GnssSystem sys) {
  if (sys == GnssSystem::GPS || sys == GnssSystem::QZSS) return kRelativisticF_GPS;  // ICD's rounded value
  return -2.0 * std::sqrt(gravitationalConstant_m3ps2(sys)) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
}

bool isBeidouGeo(SatId sat) {
  return sat.sys == GnssSystem::BeiDou && (sat.prn <= 5 || sat.prn >= 59);
}

namespace {

/** Eccentric anomaly E from M = E - e sin E (Newton's method, |dE| < 1e-13, bounded iterations). */
double solveKepler(double meanAnomaly_rad, double e) {
  double E = meanAnomaly_rad;
  for (int i = 0; i < 30; ++i) {
    const double dE = (E - e * std::sin(E) - meanAnomaly_rad) / (1.0 - e * std::cos(E));
    E -= dE;
    if (std::fabs(dE) < 1e-13) break;
  }
  return E;
}

/** Rotation of the axes about Z by phi: R_z(phi) = [c s 0; -s c 0; 0 0 1]. */
Eigen::Matrix3d rotZ(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix3d r;
  r << c, s, 0, -s, c, 0, 0, 0, 1;
  return r;
}
/** d R_z / d phi. */
Eigen::Matrix3d rotZDerivative(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix3d r;
  r << -s, c, 0, -c, -s, 0, 0, 0, 0;
  return r;
}
/** Rotation of the axes about X by phi: R_x(phi) = [1 0 0; 0 c s; 0 -s c]. */
Eigen::Matrix3d rotX(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, c, s, 0, -s, c;
  return r;
}

}  // namespace

SatelliteState keplerSatelliteState(const KeplerEphemeris& eph, const GpsTime& t) {
  const GnssSystem sys = eph.sat.sys;
  const double gm = gravitationalConstant_m3ps2(sys);
  const double omegaE = earthRotationRate_radps(sys);
  const bool geo = isBeidouGeo(eph.sat);

  const double a = eph.sqrtA_sqrtm * eph.sqrtA_sqrtm;
  const double tk = t - eph.toe;
  const double n = std::sqrt(gm / (a * a * a)) + eph.deltaN_radps;  // corrected mean motion
  const double e = eph.e;
  const double E = solveKepler(eph.m0_rad + n * tk, e);
  const double sinE = std::sin(E), cosE = std::cos(E);
  const double oneMinusECosE = 1.0 - e * cosE;
  const double sqrt1mE2 = std::sqrt(1.0 - e * e);
  const double nu = std::atan2(sqrt1mE2 * sinE, cosE - e);  // true anomaly
  const double phi = nu + eph.omega_rad;                     // argument of latitude
  const double s2 = std::sin(2 * phi), c2 = std::cos(2 * phi);

  const double u = phi + eph.cus_rad * s2 + eph.cuc_rad * c2;
  const double r = a * oneMinusECosE + eph.crs_m * s2 + eph.crc_m * c2;
  const double inc = eph.i0_rad + eph.cis_rad * s2 + eph.cic_rad * c2 + eph.iDot_radps * tk;

  // Rates: dE/dt = n / (1 - e cosE), dnu/dt = sqrt(1-e^2) dE/dt / (1 - e cosE).
  const double Edot = n / oneMinusECosE;
  const double phiDot = sqrt1mE2 * Edot / oneMinusECosE;
  const double uDot = phiDot * (1.0 + 2.0 * (eph.cus_rad * c2 - eph.cuc_rad * s2));
  const double rDot = a * e * sinE * Edot + 2.0 * phiDot * (eph.crs_m * c2 - eph.crc_m * s2);
  const double iDot = eph.iDot_radps + 2.0 * phiDot * (eph.cis_rad * c2 - eph.cic_rad * s2);

  // Position in the orbital plane and its rate.
  const double xp = r * std::cos(u), yp = r * std::sin(u);
  const double xpDot = rDot * std::cos(u) - r * std::sin(u) * uDot;
  const double ypDot = rDot * std::sin(u) + r * std::cos(u) * uDot;

  // Longitude of the ascending node: ECEF for all but BeiDou GEO, which is computed in an
  // inertial-like frame (no -omega_e tk) and rotated afterwards.
  const double omegaRate = geo ? eph.omegaDot_radps : eph.omegaDot_radps - omegaE;
  const double bigOmega = eph.omega0_rad + omegaRate * tk - omegaE * eph.toeSow_s;
  const double sO = std::sin(bigOmega), cO = std::cos(bigOmega);
  const double sI = std::sin(inc), cI = std::cos(inc);

  Eigen::Vector3d pos(xp * cO - yp * cI * sO, xp * sO + yp * cI * cO, yp * sI);
  Eigen::Vector3d vel(xpDot * cO - ypDot * cI * sO + yp * sI * sO * iDot - pos.y() * omegaRate,
                      xpDot * sO + ypDot * cI * cO - yp * sI * cO * iDot + pos.x() * omegaRate,
                      ypDot * sI + yp * cI * iDot);

  if (geo) {
    // BDS-SIS-ICD: X_GK = R_Z(omega_e tk) R_X(-5 deg) X_G.
    const Eigen::Matrix3d rx = rotX(-5.0 * kDegToRad);
    const double angle = omegaE * tk;
    const Eigen::Matrix3d rz = rotZ(angle);
    const Eigen::Vector3d pg = rx * pos, vg = rx * vel;
    pos = rz * pg;
    vel = rz * vg + omegaE * rotZDerivative(angle) * pg;
  }

  SatelliteState out;
  out.pos_m = pos;
  out.vel_mps = vel;
  const double dtc = t - eph.toc;
  const double f = relativisticF(sys);
  out.clockBias_s = eph.af0_s + eph.af1_sps * dtc + eph.af2_sps2 * dtc * dtc + f * e * eph.sqrtA_sqrtm * sinE;
  out.clockDrift_sps = eph.af1_sps + 2.0 * eph.af2_sps2 * dtc + f * e * eph.sqrtA_sqrtm * cosE * Edot;
  out.accuracy_m = eph.accuracy_m;
  return out;
}

}  // namespace gss::gnss
