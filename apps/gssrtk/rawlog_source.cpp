#include "rawlog_source.h"

#include <utility>

#include "gss/gnss/error.h"
#include "obs_plugin.h"

namespace gss::app {

namespace {

/** The records a header event (RINEX epoch flags 2-5) changes and the processing uses; gssrtk
 *  convert repeats a station's header object exactly when one of the first six differs. Compared
 *  field by field, without copying, once per epoch. */
bool sameStation(const gnss::RinexObsHeader& a, const gnss::RinexObsHeader& b) {
  return a.hasApproxPosition == b.hasApproxPosition && a.approxPosition_m == b.approxPosition_m &&
         a.antennaDeltaHen_m == b.antennaDeltaHen_m && a.markerName == b.markerName && a.antennaType == b.antennaType &&
         a.receiverType == b.receiverType && a.glonassChannels == b.glonassChannels;
}

}  // namespace

RawlogStationSource::RawlogStationSource(const std::string& rawlogPath, obs::StationRole role)
    : path_(rawlogPath), role_(role), source_(rawlogPlugin().openRawlog(rawlogPath)) {
  const gnss::RinexObsHeader* h = source_->header(role_);
  if (!h)  // (obs::sensorLabelOf lives in the plugin, which the CLI does not link)
    throw gnss::InputError(path_, 0,
                           std::string("no ") + (role_ == obs::StationRole::Base ? "BASE" : "ROVER") +
                               " station in this rawlog (no header object with that sensorLabel before the first epoch)");
  header_ = *h;
}

void RawlogStationSource::refreshHeader() {
  // The plugin has read every object before its next epoch, so the latest header object of the
  // station is the one valid for that epoch, as a RINEX header event is for the epochs after it.
  const gnss::RinexObsHeader* live = source_->header(role_);
  if (live && !sameStation(*live, header_)) header_ = *live;
}

bool RawlogStationSource::next(gnss::ObservationEpoch& epoch) {
  for (;;) {
    refreshHeader();
    if (!source_->next(buffer_)) return false;
    if (buffer_.role == role_) {
      std::swap(epoch, buffer_.epoch);
      return true;
    }
    if (role_ == obs::StationRole::Rover && buffer_.role == obs::StationRole::Other)
      warnings_.add("epochs of other stations skipped", "sensorLabel " + buffer_.sensorLabel);
  }
}

}  // namespace gss::app
