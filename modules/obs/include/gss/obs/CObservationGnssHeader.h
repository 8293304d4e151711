#pragma once
/** @file CObservationGnssHeader.h
 *  The RINEX observation header of one receiver (marker, receiver, antenna, observation types,
 *  GLONASS slots, phase shifts, ...) as an MRPT observation. `gssrtk convert` writes one per
 *  receiver before its first epoch (and again when a header event changes it), so that a rawlog
 *  can be turned back into RINEX without losing the header. `sensorLabel` is that of the epochs
 *  ("ROVER" / "BASE"); `timestamp` is the first epoch's. `header.lines` is not serialized. */
#include <mrpt/obs/CObservation.h>

#include "gss/gnss/rinex_obs.h"

namespace gss::obs {

class CObservationGnssHeader : public mrpt::obs::CObservation {
  DEFINE_SERIALIZABLE(CObservationGnssHeader, gss::obs)

 public:
  CObservationGnssHeader() = default;

  gss::gnss::RinexObsHeader header;

  /** Sensor pose: the antenna offset (ANTENNA: DELTA H/E/N) as x = east, y = north, z = up. */
  void getSensorPose(mrpt::poses::CPose3D& out) const override;
  void setSensorPose(const mrpt::poses::CPose3D& p) override;
  using mrpt::obs::CObservation::getSensorPose;
  using mrpt::obs::CObservation::setSensorPose;
  void getDescriptionAsText(std::ostream& o) const override;
};

}  // namespace gss::obs
