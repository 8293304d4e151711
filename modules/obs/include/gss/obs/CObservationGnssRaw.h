#pragma once
/** @file CObservationGnssRaw.h
 *  One receiver epoch of decoded GNSS raw observations as an MRPT observation, so that it can
 *  travel in rawlogs and be shown by rawlog-edit / RawLogViewer (with libgss_obs.so as plugin).
 *  MRPT 2.5 has no class for decoded pseudorange / carrier phase / Doppler, hence this one.
 *
 *  Time convention: `timestamp` (the MRPT TTimeStamp, 100 ns ticks, UTC like every MRPT sensor
 *  timestamp) = receiver time tag in GPST minus GPS-UTC leap seconds (gss::gnss::gpsMinusUtc_s),
 *  rounded to 100 ns. The exact GPST tag is kept in `epoch.time` (integer seconds + fraction):
 *  processing uses that one, never the TTimeStamp. */
#include <mrpt/obs/CObservation.h>
#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>

#include "gss/gnss/observation.h"

namespace gss::obs {

/** MRPT UTC timestamp of a GPST instant (leap seconds from the built-in table, 100 ns rounding). */
mrpt::system::TTimeStamp gpstToMrptTimestamp(const gss::gnss::GpsTime& t);

class CObservationGnssRaw : public mrpt::obs::CObservation {
  DEFINE_SERIALIZABLE(CObservationGnssRaw, gss::obs)

 public:
  CObservationGnssRaw() = default;

  /** The epoch: GPST tag, flag, receiver clock offset and the flat satellite/signal lists. */
  gss::gnss::ObservationEpoch epoch;
  /** APPROX POSITION XYZ of the RINEX header (ECEF, m); valid when hasApproxPosition. */
  bool hasApproxPosition = false;
  Eigen::Vector3d approxPosition_m = Eigen::Vector3d::Zero();
  /** Antenna reference point relative to the marker, in the marker's local ENU frame:
   *  x = east, y = north, z = up (ANTENNA: DELTA H/E/N), no rotation. */
  mrpt::poses::CPose3D sensorPose;

  /** Sets epoch.time and `timestamp` together (see the time convention above). */
  void setGpsTime(const gss::gnss::GpsTime& t);
  /** ANTENNA: DELTA H/E/N (up, east, north) <-> sensorPose. */
  void setAntennaDeltaHen(const Eigen::Vector3d& hen_m);
  Eigen::Vector3d antennaDeltaHen() const;

  void getSensorPose(mrpt::poses::CPose3D& out) const override { out = sensorPose; }
  void setSensorPose(const mrpt::poses::CPose3D& p) override { sensorPose = p; }
  using mrpt::obs::CObservation::getSensorPose;
  using mrpt::obs::CObservation::setSensorPose;
  /** A summary and one table row per signal (satellite, code, C, L, D, S, LLI, SSI). */
  void getDescriptionAsText(std::ostream& o) const override;
};

}  // namespace gss::obs
