#include "gss/io/local_frame.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gss::io {

LocalFrame::LocalFrame(const Eigen::Vector3d& originEcef_m)
    : origin_m_(originEcef_m), geodetic_(gnss::ecefToGeodetic(originEcef_m)), R_(gnss::ecefToEnuRotation(geodetic_)) {}

Eigen::Matrix3d enuCovarianceAt(const Eigen::Vector3d& ecef_m, const Eigen::Matrix3d& ecefCov_m2) {
  const Eigen::Matrix3d R = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(ecef_m));
  return R * ecefCov_m2 * R.transpose();
}

double signedSqrt(double c) { return c < 0.0 ? -std::sqrt(-c) : std::sqrt(c); }
double sigmaOf(double variance_m2) { return std::sqrt(std::max(variance_m2, 0.0)); }

double printable(double v, int decimals) {
  const double scale = std::pow(10.0, std::clamp(decimals, 0, 9));
  const double r = std::round(v * scale) / scale;
  return r == 0.0 ? 0.0 : r;  // -0.0 == 0.0: replaced by +0.0
}

namespace {
/** UTC expressed on the GPS-like second count: t - (GPS-UTC). */
gnss::GpsTime utcCount(const gnss::GpsTime& gpst) { return gpst - double(gnss::gpsMinusUtc_s(gpst)); }
}  // namespace

gnss::CalendarTime utcCalendar(const gnss::GpsTime& gpst, int decimals) {
  const gnss::GpsTime u = utcCount(gpst);
  const double scale = std::pow(10.0, std::clamp(decimals, 0, 9));
  // fromSeconds normalises a fraction rounded up to 1 into the next second.
  const gnss::GpsTime rounded = gnss::GpsTime::fromSeconds(u.wholeSeconds(), std::round(u.fraction() * scale) / scale);
  return rounded.toCalendar();
}

UtcText utcIso8601Text(const gnss::GpsTime& gpst, int decimals) {
  decimals = std::clamp(decimals, 0, 6);
  const gnss::CalendarTime c = utcCalendar(gpst, decimals);
  UtcText t;
  std::snprintf(t.text, sizeof t.text, "%04d-%02d-%02dT%02d:%02d:%0*.*fZ", c.year, c.month, c.day, c.hour, c.minute,
                decimals ? decimals + 3 : 2, decimals, c.second);
  return t;
}

std::string utcIso8601(const gnss::GpsTime& gpst, int decimals) { return utcIso8601Text(gpst, decimals).text; }

WeekTow roundedWeekTow(const gnss::GpsTime& t, int decimals) {
  const double scale = std::pow(10.0, std::clamp(decimals, 0, 9));
  WeekTow w{t.week(), std::round(t.tow_s() * scale) / scale};
  if (w.tow_s >= double(gnss::kSecondsPerWeek)) {
    w.tow_s -= double(gnss::kSecondsPerWeek);
    ++w.week;
  }
  return w;
}

double unixTimeUtc_s(const gnss::GpsTime& gpst) {
  constexpr double kGpsEpochUnix_s = 315964800.0;  // 1980-01-06T00:00:00Z
  const gnss::GpsTime u = utcCount(gpst);
  return double(u.wholeSeconds()) + kGpsEpochUnix_s + u.fraction();
}

}  // namespace gss::io
