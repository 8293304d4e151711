#pragma once
/** @file local_frame.h
 *  Geometry and time helpers shared by the solution writers: the local east/north/up frame at an
 *  origin, covariances rotated into it, and UTC calendar times from GPST. */
#include <string>

#include <Eigen/Core>

#include "gss/gnss/geodesy.h"
#include "gss/gnss/time.h"

namespace gss::io {

/** The local tangent frame at `origin`: enu = R (ecef - origin), with R the rows east, north, up. */
class LocalFrame {
 public:
  explicit LocalFrame(const Eigen::Vector3d& originEcef_m);
  Eigen::Vector3d toEnu(const Eigen::Vector3d& ecef_m) const { return R_ * (ecef_m - origin_m_); }
  /** C_enu = R C_ecef R^T. */
  Eigen::Matrix3d toEnuCovariance(const Eigen::Matrix3d& ecefCov_m2) const { return R_ * ecefCov_m2 * R_.transpose(); }
  const Eigen::Vector3d& originEcef_m() const { return origin_m_; }
  const gnss::Geodetic& originGeodetic() const { return geodetic_; }
  const Eigen::Matrix3d& rotation() const { return R_; }

 private:
  Eigen::Vector3d origin_m_;
  gnss::Geodetic geodetic_;
  Eigen::Matrix3d R_;
};

/** The ECEF covariance rotated into the local frame at the position itself (what RTKLIB's llh
 *  .pos and NMEA GST report). */
Eigen::Matrix3d enuCovarianceAt(const Eigen::Vector3d& ecef_m, const Eigen::Matrix3d& ecefCov_m2);

/** sign(c) sqrt(|c|): RTKLIB's way of printing a covariance in metres. */
double signedSqrt(double c);
/** sqrt(max(v, 0)): a standard deviation from a variance that rounding may have made negative. */
double sigmaOf(double variance_m2);

/** `v` rounded to `decimals` digits, without the sign of a negative zero: -0.00001 prints as
 *  "0.0000", not "-0.0000". */
double printable(double v, int decimals);

/** UTC calendar time of a GPST instant (leap seconds from gnss::gpsMinusUtc_s), with the seconds
 *  rounded to `decimals` digits first, so that 59.9996 s becomes the next minute, not "60.000". */
gnss::CalendarTime utcCalendar(const gnss::GpsTime& gpst, int decimals);
/** ISO 8601 UTC, e.g. "2024-06-24T08:19:42.000Z" (`decimals` digits of seconds, 0..6). */
std::string utcIso8601(const gnss::GpsTime& gpst, int decimals = 3);
/** The same into a caller's buffer (no allocation, for per-epoch use); 32 bytes always suffice. */
struct UtcText {
  char text[32];
};
UtcText utcIso8601Text(const gnss::GpsTime& gpst, int decimals = 3);
/** GPS week and time of week rounded to `decimals` digits, carried into the next week when the
 *  rounding reaches 604800 s (so 604799.9996 s prints as week + 1, 0.000). */
struct WeekTow {
  int week = 0;
  double tow_s = 0.0;
};
WeekTow roundedWeekTow(const gnss::GpsTime& t, int decimals);
/** Seconds since 1970-01-01 UTC (POSIX time, leap seconds not counted) of a GPST instant. */
double unixTimeUtc_s(const gnss::GpsTime& gpst);

}  // namespace gss::io
