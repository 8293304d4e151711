#pragma once
/** @file nav_extension.h
 *  Extends the validity of real broadcast ephemerides by reusing them shifted by whole sidereal
 *  days, so a simulation can run longer than the nav files cover (issue: 24 h at 1 Hz from a few
 *  hours of real orbits).
 *
 *  A Keplerian record shifted by D seconds (toe, toc and transmission time + D) gives, at t + D,
 *  the same Earth-fixed satellite position as the original at t if the node longitude is shifted
 *  with it: the ICD's Omega_k = Omega_0 + (Omega_dot - omega_e) t_k - omega_e toe_sow depends on
 *  the week second of toe, so Omega_0' = Omega_0 + omega_e (toe_sow' - toe_sow) keeps Omega_k (t_k
 *  is unchanged; the same term appears in the BeiDou GEO formula). With D = 86164 s (one sidereal
 *  day to the second; the residual 0.1 s of Earth rotation is absorbed by the same Omega_0 term)
 *  each day repeats the ground tracks and clocks of the original day exactly. Real GPS tracks
 *  repeat about 4 min earlier each day and clocks drift: the extension is geometry-realistic, not
 *  a prediction of the real constellation.
 *
 *  GLONASS state vectors are PZ-90 (Earth-fixed) and the broadcast equations of motion (central
 *  term, J2, centrifugal, Coriolis, constant luni-solar term) do not depend on time: a record moved
 *  by any whole number of seconds (toe and frame time) integrates to the same Earth-fixed track
 *  with the same clock (tauN, gammaN refer to toe). tb must stay a whole quarter hour of UTC
 *  (ICD; RTKLIB 2.4.3 rounds every GLONASS toe to one, so a record at 08:11:04 would be used as if
 *  at 08:15:00, ~900 km off): the moved record is re-anchored at the nearest quarter hour by
 *  integrating it there (at most 7.5 min along its own orbit). After one sidereal day a real GLONASS
 *  satellite is 45 deg further along its plane (17 revolutions in 8 sidereal days), so a shifted
 *  copy and a real record of the same satellite disagree by thousands of km: a copy is added only
 *  where the satellite has no other record within 1 h of its toe (nav files spanning more than a
 *  sidereal day still get a seam per satellite and day where the copies meet the originals). */
#include "gss/gnss/ephemeris.h"
#include <cstddef>
#include <cstdint>

#include "gss/gnss/time.h"

namespace gss::sim {

constexpr double kSiderealDayShift_s = 86164.0;

/** A copy of a Keplerian record moved by `shift_s` whole seconds (see the file comment). */
gnss::KeplerEphemeris shiftKeplerEphemeris(const gnss::KeplerEphemeris& k, int64_t shift_s);

/** A copy of a GLONASS record moved by `shift_s` whole seconds and re-anchored at the nearest UTC
 *  quarter hour (see the file comment): at t + shift_s it gives the original's state at t. */
gnss::GlonassEphemeris shiftGlonassEphemeris(const gnss::GlonassEphemeris& g, int64_t shift_s);

/** Adds to `nav` the Keplerian and GLONASS records shifted by +-n sidereal days (n >= 1) whose toe
 *  falls in [first - margin_s, last + margin_s] (GLONASS: only where the satellite has no record
 *  within 1 h); returns the number of records added. */
std::size_t extendBySiderealDays(gnss::NavigationData& nav, const gnss::GpsTime& first, const gnss::GpsTime& last,
                                 double margin_s = 4 * 3600.0);

}  // namespace gss::sim
