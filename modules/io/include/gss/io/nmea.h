#pragma once
/** @file nmea.h
 *  NMEA 0183 sentence pieces (IEC 61162-1): checksum, sentence framing, the GGA / GST / RMC
 *  fields our writer emits, and splitting a received sentence into fields.
 *    $<body>*HH<CR><LF>, HH = XOR of every character of <body>, two upper-case hex digits.
 *  Latitude "ddmm.mmmmmmm,N", longitude "dddmm.mmmmmmm,E" (7 decimals of minutes = 0.2 mm), UTC
 *  time of day "hhmmss.sss". */
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/geodesy.h"
#include "gss/gnss/time.h"
#include "gss/io/solution_record.h"

namespace gss::io::nmea {

/** XOR of the `n` characters of `body` (the text between '$' and '*'). */
unsigned checksum(const char* body, std::size_t n);
/** Appends "$" body "*HH\r\n". */
void appendSentence(const std::string& body, std::string& out);

/** GGA fix quality of an RTKLIB quality: fix 4 (RTK), float 5 (float RTK), single 1 (GPS fix),
 *  dgps and sbas 2 (DGPS fix), ppp 5, none 0 (invalid). */
int ggaQuality(SolutionQuality q);

/** "ddmm.mmmmmmm,N" (or ",S"): minutes rounded first, so 59.99999999' carries into the degree. */
void appendLatitude(double lat_deg, std::string& out);
/** "dddmm.mmmmmmm,E" (or ",W"). */
void appendLongitude(double lon_deg, std::string& out);
/** "hhmmss.sss" of a UTC calendar time (already rounded to the millisecond). */
void appendTimeOfDay(const gnss::CalendarTime& utc, std::string& out);

/** 1-sigma horizontal error ellipse of a north/east covariance: semi-axes [m] and the orientation
 *  of the semi-major axis [deg from true north, clockwise, in [0, 180)]:
 *    lambda = (Cnn + Cee)/2 +- sqrt(((Cnn - Cee)/2)^2 + Cne^2),  theta = atan2(2 Cne, Cnn - Cee) / 2. */
struct ErrorEllipse {
  double semiMajor_m = 0, semiMinor_m = 0, orientation_deg = 0;
};
ErrorEllipse errorEllipse(double cnn_m2, double cee_m2, double cne_m2);

/** The *Body functions replace `body` (its capacity is reused) with the sentence body, without
 *  '$' and checksum.
 *  GGA of one epoch: UTC time, position, quality, satellites, empty
 *  HDOP (not computed), altitude = ellipsoidal height and geoid separation 0.000 (no geoid model:
 *  altitude + separation is the ellipsoidal height), age of differential and station 0000 for
 *  RTK epochs. Talker "GP". */
void ggaBody(const PosRecord& r, const gnss::Geodetic& g, const gnss::CalendarTime& utc, std::string& body);
/** GST body: empty range RMS, error ellipse, sigma of latitude, longitude, altitude [m]. */
void gstBody(const gnss::CalendarTime& utc, const Eigen::Matrix3d& enuCov_m2, std::string& body);
/** RMC body: time, status A, position, empty speed and course, date ddmmyy, mode (A single,
 *  D dgps/sbas, R RTK fix, F float RTK): carries the date that GGA lacks. */
void rmcBody(const PosRecord& r, const gnss::Geodetic& g, const gnss::CalendarTime& utc, std::string& body);

/** Splits "$BODY*HH" (trailing CR/LF and blanks ignored) into the comma-separated fields of BODY
 *  (fields[0] is the address, e.g. "GPGGA"). Returns false when the line is not a sentence; sets
 *  `checksumOk` false when a checksum is present and does not match (absent: true). */
bool splitSentence(const std::string& line, std::vector<std::string>& fields, bool& checksumOk);

}  // namespace gss::io::nmea
