#pragma once
/** @file rinex_nav.h
 *  RINEX navigation files: 2.x (GPS 'N', GLONASS 'G', Galileo 'E'/'L'; SBAS 'H' skipped), 3.00-3.05
 *  mixed or single-system, and 4.00 (EPH LNAV/INAV/FNAV/D1/D2/FDMA records, ION and STO records;
 *  other message types and EOP are skipped and counted). Plain or gzip input.
 *
 *  All times are converted to GPST: BeiDou toc/toe from BDT, GLONASS toc and frame time from UTC(SU)
 *  with the leap-second table. Galileo records are classed I/NAV or F/NAV from the data-source word
 *  (bit 9: clock for E5b/E1 -> I/NAV, bit 8: E5a/E1 -> F/NAV), BeiDou D1/D2 by PRN (GEO: D2).
 *
 *  Bad input (not a navigation file, unknown version, missing END OF HEADER, truncated record,
 *  non-numeric field, malformed epoch) throws InputError naming the file, line and problem;
 *  skippable oddities (unsupported record kinds, implausible elements, out-of-range PRN) are counted
 *  in NavigationData::warnings. */
#include <string>

#include "gss/gnss/ephemeris.h"
#include "gss/gnss/line_reader.h"

namespace gss::gnss {

/** Reads one navigation file. */
NavigationData readRinexNav(const std::string& path);
/** Reads one navigation file and appends its records to `into` (iono, leap seconds and time-system
 *  corrections already present in `into` are kept). */
void readRinexNav(const std::string& path, NavigationData& into);
/** Same, from an open line source (for in-memory input and fuzzing). */
void readRinexNav(LineReader& reader, NavigationData& into);

}  // namespace gss::gnss
