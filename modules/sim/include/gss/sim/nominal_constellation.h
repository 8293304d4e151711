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
 *  - GLONASS: 24 slots, 3 planes 120 deg apart, Walker 24/3/1 (45 deg between the slots of a
 *    plane, 15 deg between planes), a = 25508 km (19130 km altitude), i = 64.8 deg, slots 1..24
 *    (plane 1: 1-8), FDMA channels as the real assignment (antipodal slots share k, k in -7..6).
 *    Broadcast as PZ-90 state vectors every 30 min (tb on the UTC half hours): the state at the tb
 *    nearest the reference comes from the Kepler orbit of the slot, every other record from the
 *    previous one through the broadcast model itself (gnss::glonassSatelliteState: central term,
 *    J2, Earth rotation; luni-solar accelerations 0). Records from a pure Kepler orbit would
 *    disagree with that model by ~25 m after 15 min (J2), i.e. jump by up to ~50 m at every record
 *    switch; sampled this way consecutive records describe one orbit (< 1 cm at the switch).
 *    |tauN| < 0.2 ms, |gammaN| < 1e-12 from the seed.
 *  The plane node longitudes are taken at the reference epoch (the constellation is not tied to
 *  a real almanac). Eccentricities 0.001-0.01 and clock offsets (|af0| < 0.5 ms, |af1| < 1e-11)
 *  come from the seed. Klobuchar coefficients: a typical broadcast set (see .cpp). */
#include <cstdint>
#include <vector>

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

/** GLONASS records are 30 min apart whatever `recordInterval_s` (the ICD's tb spacing; the store
 *  and RTKLIB use a record for +-30 min). */
constexpr double kNominalGlonassInterval_s = 1800;

/** FDMA frequency channel k of nominal GLONASS slot 1..24 (0 for any other number). */
int nominalGlonassChannel(int slot);

/** ECEF state at `t` of the Kepler orbit of nominal GLONASS slot 1..24 (elements above, referred
 *  to `reference`); the record nearest the reference is this state. */
gnss::SatelliteState nominalGlonassKeplerState(int slot, const gnss::GpsTime& reference, const gnss::GpsTime& t,
                                               uint64_t seed);

/** The GLONASS records of the nominal constellation covering [first - 30 min, last + 30 min]. */
std::vector<gnss::GlonassEphemeris> makeNominalGlonass(const NominalConstellationSettings& s);

}  // namespace gss::sim
