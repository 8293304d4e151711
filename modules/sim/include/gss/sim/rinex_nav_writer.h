#pragma once
/** @file rinex_nav_writer.h
 *  RINEX 3.04 navigation writer for Keplerian broadcast records (GPS LNAV, Galileo I/NAV, BeiDou
 *  D1, QZSS LNAV) and GLONASS FDMA state vectors, with the GPS/BeiDou Klobuchar header records.
 *  Field layout per RINEX 3.04 tables A6 (GPS), A8 (Galileo), A10 (GLONASS), A14 (BeiDou). Epoch
 *  tags are in each system's own time (BDT for BeiDou, UTC for GLONASS with the leap seconds of
 *  gnss::gpsMinusUtc_s, which is what our reader applies), as the format requires. Writes
 *  `path`.tmp and renames. */
#include <string>
#include <vector>

#include "gss/gnss/ephemeris.h"

namespace gss::sim {

/** Writes the Keplerian and GLONASS records of `nav` (and its Klobuchar coefficients); `comments` go to
 *  COMMENT lines (cut to 60 characters). Throws std::runtime_error on an I/O error. */
void writeRinexNav(const std::string& path, const gnss::NavigationData& nav, const std::vector<std::string>& comments);

}  // namespace gss::sim
