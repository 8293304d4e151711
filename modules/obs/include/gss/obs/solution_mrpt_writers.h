#pragma once
/** @file solution_mrpt_writers.h
 *  The MRPT outputs of `gssrtk solve --out` (reached by the CLI through RawlogPluginApi::
 *  openSolutionWriter, since the CLI does not link MRPT):
 *
 *  GpsSolutionRawlogWriter (.rawlog): an observations-only rawlog; first one
 *    mrpt::obs::CObservationComment with the run description and the origin, then per epoch one
 *    mrpt::obs::CObservationGPS, sensorLabel "GNSS_SOLUTION", timestamp = the epoch in UTC,
 *    has_satellite_timestamp true, holding
 *      - Message_NMEA_GGA: UTC time, latitude/longitude [deg], fix_quality (4 fix, 5 float, 1 single,
 *        2 dgps), altitude_meters = orthometric_altitude = ellipsoidal height, geoidal_distance 0
 *        (no geoid model), satellitesUsed, thereis_HDOP false;
 *      - Message_TOPCON_PZS: latitude/longitude/height_meters (ellipsoidal), hasCartesianPosVel
 *        with cartesian_x/y/z = the ECEF position [m], hasPosCov with pos_covariance = the ECEF
 *        position covariance [m^2] in its upper-left 3x3 block (row/column 4, the clock, zero; float),
 *        Fix 1. MRPT 2.5 has no covariance field in CObservationGPS, and PZS is the one message it
 *        can read back that holds a full position covariance (its Novatel INSCOVS, ENU, is not in
 *        its message factory). Built against an MRPT whose CObservationGPS has `covariance_enu`,
 *        that field is set too, with the covariance in the local east/north/up frame.
 *  Pose3dTextSolutionWriter (.pose3d): mrpt::poses::CPose3DInterpolator text, readable by
 *    CPose3DInterpolator::loadFromTextFile (which ignores '#' lines, where the geodetic origin is
 *    written): per epoch "t x y z yaw pitch roll", t = UNIX time UTC [s] (MRPT's "double time_t"),
 *    x y z = east, north, up [m] of the local tangent frame at the origin, angles 0.
 *  Both stage their file like every gss::io::SolutionWriter. */
#include <memory>
#include <string>

#include "gss/io/solution_writer.h"

namespace gss::obs {

/** "rawlog" or "pose3d" (gss::io::toString of the format); throws std::invalid_argument for
 *  another kind, gss::gnss::InputError when the file cannot be created. */
std::unique_ptr<io::SolutionWriter> openMrptSolutionWriter(const std::string& kind, const std::string& path);

}  // namespace gss::obs
