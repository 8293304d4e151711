#pragma once
/** @file nominal_constellation.h
 *  A synthetic broadcast navigation data set for runs without real nav files: circular-ish Kepler
 *  orbits with nodal precession and no harmonic terms, one record per satellite every
 *  `recordInterval_s`, all records of one satellite describing the same continuous orbit (the
 *  store may switch records at any time without a jump).
 *
 *  Orbital elements (documented in doc/simulator.md):
 *  - GPS: the baseline 24-slot constellation, 6 planes 60 deg apart, 4 unevenly spaced slots per
 *    plane (slot arguments of latitude as in the GPS SPS Performance Standard 2008, table 3.2-1),
 *    a = 26559.7 km, i = 55 deg, node rate -8.0e-9 rad/s. PRNs 1..24 in slot order A1..F4.
 *  - Galileo: Walker 24/3/1, a = 29600.3 km, i = 56 deg, PRNs 1..24.
 *  - BeiDou MEO: Walker 24/3/1, a = 27906.1 km, i = 55 deg, PRNs 19..42 (MEO numbering).
 *  The plane node longitudes are taken at the reference epoch (the constellation is not tied to
 *  a real almanac). Eccentricities 0.001-0.01 and clock offsets (|af0| < 0.5 ms, |af1| < 1e-11)
 *  come from the seed. Klobuchar coefficients: a typical broadcast set (see .cpp). */
#include <cstdint>

#include "gss/gnss/ephemeris.h"
#include "gss/gnss/satellite.h"
#include "gss/gnss/time.h"

namespace gss::sim {

struct NominalConstellationSettings {
  gnss::SystemMask systems = gnss::systemBit(gnss::GnssSystem::GPS) | gnss::systemBit(gnss::GnssSystem::Galileo);
  gnss::GpsTime reference;     ///< epoch of the node longitudes and slot arguments
  gnss::GpsTime first, last;   ///< records cover [first, last] (toe from first - interval)
  double recordInterval_s = 7200;
  uint64_t seed = 1;
};

/** Records of the chosen systems plus Klobuchar coefficients. */
gnss::NavigationData makeNominalNavigation(const NominalConstellationSettings& s);

}  // namespace gss::sim
