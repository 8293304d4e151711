#pragma once
/** @file CObservationGnssNav.h
 *  Broadcast navigation data (Kepler and GLONASS ephemerides, ionosphere and time-system
 *  parameters) as an MRPT observation, so that one rawlog is self-contained: no side nav file.
 *  Written before the first epoch by `gssrtk convert`; `timestamp` is that of the first epoch. */
#include <mrpt/obs/CObservation.h>

#include "gss/gnss/ephemeris.h"

namespace gss::obs {

class CObservationGnssNav : public mrpt::obs::CObservation {
  DEFINE_SERIALIZABLE(CObservationGnssNav, gss::obs)

 public:
  CObservationGnssNav() = default;

  /** The navigation records. `nav.warnings` is not serialized (it describes the reading). */
  gss::gnss::NavigationData nav;

  /** A navigation message has no sensor: the pose is the identity and cannot be set. */
  void getSensorPose(mrpt::poses::CPose3D& out) const override { out = mrpt::poses::CPose3D(); }
  void setSensorPose(const mrpt::poses::CPose3D&) override {}
  using mrpt::obs::CObservation::getSensorPose;
  using mrpt::obs::CObservation::setSensorPose;
  /** Counts per system, ionosphere parameters and one line per ephemeris. */
  void getDescriptionAsText(std::ostream& o) const override;
};

}  // namespace gss::obs
