#pragma once
/** @file nmea_reader.h
 *  Positions from an NMEA 0183 log (GGA sentences of any talker: GP, GN, GL, ...), e.g. a
 *  reference receiver's output used as truth by `gssrtk eval`.
 *  - Height: ellipsoidal = altitude (field 9) + geoid separation (field 11, 0 when empty).
 *  - Date: GGA carries only the UTC time of day; the date comes from the latest RMC (ddmmyy) or ZDA
 *    (dd,mm,yyyy) sentence; before any, from `dateHint` (the day whose instant lies within 12 h of
 *    the hint, e.g. the first solution epoch); a time of day more than 12 h before the previous one
 *    starts the next day. UTC becomes GPST with the leap-second table of gss/gnss/time.h.
 *  - Skipped and counted in the warnings: lines that are not sentences, bad checksums, GGA with
 *    quality 0 (invalid) or unreadable fields. No GGA at all, or a GGA without any date to attach
 *    it to, is an InputError naming the file and line. */
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/error.h"
#include "gss/gnss/line_reader.h"
#include "gss/gnss/time.h"

namespace gss::io {

struct NmeaFix {
  gnss::GpsTime time;                                 ///< GPST
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< ECEF
  int ggaQuality = 0;                                 ///< 1 GPS, 2 DGPS, 4 RTK fix, 5 float RTK, ...
  int numSatellites = 0;
};

std::vector<NmeaFix> readNmea(gnss::LineReader& in, const std::optional<gnss::GpsTime>& dateHint,
                              gnss::WarningCounter& warnings);
std::vector<NmeaFix> readNmeaFile(const std::string& path, const std::optional<gnss::GpsTime>& dateHint,
                                  gnss::WarningCounter& warnings);
/** True when the first non-blank line of the (plain or gzip) file starts with '$'. */
bool looksLikeNmeaFile(const std::string& path);

}  // namespace gss::io
