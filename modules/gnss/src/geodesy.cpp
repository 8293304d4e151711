#include "gss/gnss/geodesy.h"

#include <algorithm>
#include <cmath>

#include "gss/gnss/constants.h"

namespace gss::gnss {

namespace {
constexpr double kE2 = kWgs84F * (2.0 - kWgs84F);  // first eccentricity squared
}

Geodetic ecefToGeodetic(const Eigen::Vector3d& r) {
  // Fixed-point iteration on latitude (converges to < 1e-12 rad in a few steps for |h| < 1e7 m).
  const double p2 = r.x() * r.x() + r.y() * r.y();
  const double p = std::sqrt(p2);
  Geodetic g;
  if (p2 + r.z() * r.z() <= 0.0) {
    g.height_m = -kWgs84A_m;
    return g;
  }
  double z = r.z(), zk = 0.0, v = kWgs84A_m;
  for (int i = 0; i < 20 && std::fabs(z - zk) >= 1e-4; ++i) {
    zk = z;
    const double sinp = z / std::sqrt(p2 + z * z);
    v = kWgs84A_m / std::sqrt(1.0 - kE2 * sinp * sinp);
    z = r.z() + v * kE2 * sinp;
  }
  g.lat_rad = p2 > 1e-12 ? std::atan(z / p) : (r.z() > 0.0 ? kPi / 2.0 : -kPi / 2.0);
  g.lon_rad = p2 > 1e-12 ? std::atan2(r.y(), r.x()) : 0.0;
  g.height_m = std::sqrt(p2 + z * z) - v;
  return g;
}

Eigen::Vector3d geodeticToEcef(const Geodetic& g) {
  const double sinp = std::sin(g.lat_rad), cosp = std::cos(g.lat_rad);
  const double sinl = std::sin(g.lon_rad), cosl = std::cos(g.lon_rad);
  const double v = kWgs84A_m / std::sqrt(1.0 - kE2 * sinp * sinp);
  return {(v + g.height_m) * cosp * cosl, (v + g.height_m) * cosp * sinl, (v * (1.0 - kE2) + g.height_m) * sinp};
}

Eigen::Matrix3d ecefToEnuRotation(const Geodetic& o) {
  const double sinp = std::sin(o.lat_rad), cosp = std::cos(o.lat_rad);
  const double sinl = std::sin(o.lon_rad), cosl = std::cos(o.lon_rad);
  Eigen::Matrix3d R;
  R << -sinl, cosl, 0.0,                 //
      -sinp * cosl, -sinp * sinl, cosp,  //
      cosp * cosl, cosp * sinl, sinp;
  return R;
}

Eigen::Vector3d ecefToEnu(const Eigen::Vector3d& ecef_m, const Eigen::Vector3d& origin_m) {
  return ecefToEnuRotation(ecefToGeodetic(origin_m)) * (ecef_m - origin_m);
}

AzEl azimuthElevation(const Geodetic& rx, const Eigen::Vector3d& rxEcef_m, const Eigen::Vector3d& satEcef_m) {
  const Eigen::Vector3d los = satEcef_m - rxEcef_m;
  const Eigen::Vector3d enu = ecefToEnuRotation(rx) * (los / los.norm());
  AzEl ae;
  ae.az_rad = std::atan2(enu.x(), enu.y());
  if (ae.az_rad < 0.0) ae.az_rad += 2.0 * kPi;
  ae.el_rad = std::asin(std::clamp(enu.z(), -1.0, 1.0));
  return ae;
}

}  // namespace gss::gnss
