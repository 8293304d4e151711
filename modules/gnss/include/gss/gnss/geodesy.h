#pragma once
/** @file geodesy.h
 *  WGS-84 geodetic <-> ECEF conversions, the local ENU frame and satellite azimuth/elevation. */
#include <Eigen/Core>

namespace gss::gnss {

/** Geodetic coordinates: latitude and longitude [rad], ellipsoidal height [m] (WGS-84). */
struct Geodetic {
  double lat_rad = 0.0, lon_rad = 0.0, height_m = 0.0;
};

Geodetic ecefToGeodetic(const Eigen::Vector3d& ecef_m);
Eigen::Vector3d geodeticToEcef(const Geodetic& g);
/** Rotation R such that enu = R * (ecef - origin): rows are the east, north and up unit vectors. */
Eigen::Matrix3d ecefToEnuRotation(const Geodetic& origin);
Eigen::Vector3d ecefToEnu(const Eigen::Vector3d& ecef_m, const Eigen::Vector3d& originEcef_m);

/** Azimuth (from north, clockwise, [0, 2pi)) and elevation [rad] of a line of sight. */
struct AzEl {
  double az_rad = 0.0, el_rad = 0.0;
};
/** Azimuth/elevation of the satellite at `satEcef_m` seen from the receiver at `rxGeodetic`. */
AzEl azimuthElevation(const Geodetic& rxGeodetic, const Eigen::Vector3d& rxEcef_m, const Eigen::Vector3d& satEcef_m);

}  // namespace gss::gnss
