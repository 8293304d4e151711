#pragma once
/** @file orbit.h
 *  Satellite position, velocity and clock from one broadcast ephemeris at an instant: Keplerian
 *  elements (GPS, QZSS, Galileo, BeiDou incl. GEO) and the GLONASS state-vector integration.
 *  EphemerisStore chooses the ephemeris; these functions only evaluate it. */
#include "gss/gnss/ephemeris.h"

namespace gss::gnss {

/** Earth gravitational constant GM [m^3/s^2] of a system's broadcast orbits. */
double gravitationalConstant_m3ps2(GnssSystem sys);

/** Relativistic clock constant F = -2 sqrt(GM) / c^2 [s/sqrt(m)] of a system (IS-GPS-200 20.3.3.3.3.1). */
double relativisticF(GnssSystem sys);

/** BeiDou GEO satellites (C01-C05, C59-C63): D2 message and the GEO orbit rotation. */
bool isBeidouGeo(SatId sat);

/** State at GPST `t` from Keplerian elements (IS-GPS-200 table 20-IV; BeiDou GEO per BDS-SIS-ICD
 *  5.2.4.12). Position/velocity ECEF of t; clock af0 + af1 dt + af2 dt^2 + F e sqrtA sinE. `healthy`
 *  and `accuracy_m` are copied from the ephemeris as they are (the store judges health). */
SatelliteState keplerSatelliteState(const KeplerEphemeris& eph, const GpsTime& t);

/** State at GPST `t` from a GLONASS ephemeris: RK4 integration of the PZ-90 equations of motion
 *  with J2 and the broadcast luni-solar accelerations (GLONASS ICD 5.1 A.3.1.2), steps <= 60 s;
 *  clock tauN_s + gammaN (t - toe). */
SatelliteState glonassSatelliteState(const GlonassEphemeris& eph, const GpsTime& t);

}  // namespace gss::gnss
