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
 *  a prediction of the real constellation. GLONASS state-vector records are not extended (their
 *  Earth-fixed geometry repeats only after 8 sidereal days); they stay valid only around their toe. */
#include "gss/gnss/ephemeris.h"
#include <cstddef>
#include <cstdint>

#include "gss/gnss/time.h"

namespace gss::sim {

constexpr double kSiderealDayShift_s = 86164.0;

/** A copy of a Keplerian record moved by `shift_s` whole seconds (see the file comment). */
gnss::KeplerEphemeris shiftKeplerEphemeris(const gnss::KeplerEphemeris& k, int64_t shift_s);

/** Adds to `nav` the Keplerian records shifted by +-n sidereal days (n >= 1) whose toe falls in
 *  [first - margin_s, last + margin_s]; returns the number of records added. */
std::size_t extendBySiderealDays(gnss::NavigationData& nav, const gnss::GpsTime& first, const gnss::GpsTime& last,
                                 double margin_s = 4 * 3600.0);

}  // namespace gss::sim
