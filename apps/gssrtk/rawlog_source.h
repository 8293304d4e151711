#pragma once
/** @file rawlog_source.h
 *  One station (ROVER or BASE) of a GNSS rawlog as a gnss::EpochSource, read through the rawlog
 *  plugin (obs_plugin.h) so that the CLI never links MRPT. Rover and base each open the file on
 *  their own and skip the other's epochs: two streams side by side, one epoch each in memory,
 *  exactly like two RINEX readers. */
#include <memory>
#include <string>

#include "gss/gnss/ephemeris.h"
#include "gss/gnss/epoch_source.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/obs/rawlog_plugin.h"

namespace gss::app {

class RawlogStationSource final : public gnss::EpochSource {
 public:
  /** Opens `rawlogPath` for the epochs of `role`; throws gnss::InputError naming the rawlog when it
   *  cannot be read or holds no header object of that station. */
  RawlogStationSource(const std::string& rawlogPath, obs::StationRole role);

  const gnss::RinexObsHeader& header() const override { return header_; }
  bool next(gnss::ObservationEpoch& epoch) override;
  /** Counts the epochs of stations other than ROVER and BASE (rover source only, so that rover +
   *  base warnings do not count them twice). */
  const gnss::WarningCounter& warnings() const override { return warnings_; }
  const std::string& fileName() const override { return path_; }

  /** The navigation objects stored before the first epoch: all of them in rawlogs written by
   *  `gssrtk convert`, which puts its single navigation object there. */
  const gnss::NavigationData& navigation() const { return source_->navigation(); }

 private:
  /** Takes the station's latest header object when it differs from header_ (a header event). */
  void refreshHeader();

  std::string path_;
  obs::StationRole role_;
  std::unique_ptr<obs::GnssEpochSource> source_;
  gnss::RinexObsHeader header_;
  obs::GnssRawlogEpoch buffer_;  // reused: its vectors swap with the caller's epoch
  gnss::WarningCounter warnings_;
};

}  // namespace gss::app
