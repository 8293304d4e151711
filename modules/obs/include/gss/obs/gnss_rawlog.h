#pragma once
/** @file gnss_rawlog.h
 *  GNSS rawlogs as gssrtk writes and reads them, without MRPT headers in the interface:
 *  - layout: for each receiver one CObservationGnssHeader, then one CObservationGnssNav (if any
 *    navigation data), then the CObservationGnssRaw epochs of rover ("ROVER") and base ("BASE")
 *    merged in time order (rover first at equal times); a header object is repeated when a
 *    RINEX header event changes the station (position, antenna, marker).
 *  - GnssRawlogReader: the typed, streaming reader for processing (gssrtk solve).
 *  - convertRinexToRawlog / convertRawlogToRinex: what `gssrtk convert` runs. */
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gss/gnss/ephemeris.h"
#include "gss/gnss/observation.h"
#include "gss/gnss/rinex_obs.h"

namespace gss::obs {

enum class StationRole : uint8_t { Rover, Base, Other };
/** "ROVER", "BASE" (sensorLabel values); Other reads any other label. */
const char* sensorLabelOf(StationRole role);
StationRole roleOfSensorLabel(const std::string& label);

class RawlogReader;

/** One epoch handed out by GnssRawlogReader. */
struct GnssRawlogEpoch {
  StationRole role = StationRole::Other;
  std::string sensorLabel;
  gss::gnss::ObservationEpoch epoch;
  bool hasApproxPosition = false;
  Eigen::Vector3d approxPosition_m = Eigen::Vector3d::Zero();  ///< ECEF
  Eigen::Vector3d antennaDeltaHen_m = Eigen::Vector3d::Zero();
};

/** Streams a GNSS rawlog epoch by epoch (one object in memory). The constructor reads every
 *  header and navigation object that precedes the first epoch, so header() and navigation() are
 *  complete at once for files written by gssrtk; later nav objects are appended when met. Objects
 *  of other (registered) classes are skipped and counted. Errors: gss::gnss::InputError. */
class GnssRawlogReader {
 public:
  explicit GnssRawlogReader(const std::string& path);
  ~GnssRawlogReader();

  /** Next epoch of any station; false at the end of the file. */
  bool next(GnssRawlogEpoch& out);

  /** Latest header of a station (by role or by sensorLabel), nullptr if none was read yet. */
  const gss::gnss::RinexObsHeader* header(StationRole role) const { return header(std::string(sensorLabelOf(role))); }
  const gss::gnss::RinexObsHeader* header(const std::string& sensorLabel) const;
  const gss::gnss::NavigationData& navigation() const { return nav_; }
  std::size_t objectsRead() const;
  std::size_t epochsRead() const { return epochsRead_; }
  std::size_t objectsSkipped() const { return skipped_; }

 private:
  /** Reads objects up to the next epoch (kept in pending_); false at end of file. */
  bool readUntilEpoch();

  std::unique_ptr<RawlogReader> reader_;
  std::unique_ptr<GnssRawlogEpoch> pending_;
  bool hasPending_ = false;
  std::map<std::string, gss::gnss::RinexObsHeader> headers_;
  gss::gnss::NavigationData nav_;
  std::size_t epochsRead_ = 0, skipped_ = 0;
};

/** Counts of a conversion, for the CLI's summary. */
struct ConvertSummary {
  std::size_t roverEpochs = 0, baseEpochs = 0, keplerEphemerides = 0, glonassEphemerides = 0, objects = 0;
  std::size_t valuesDropped = 0;  ///< rawlog -> RINEX: values the RINEX writer could not write
  std::string warnings;           ///< the readers' counted warnings, one line per kind ("" if none)
};

/** RINEX observation files (rover, optional base: empty path = none) + navigation files ->
 *  rawlog at `outPath` (temp name, then rename). Memory: one epoch per receiver. Throws
 *  InputError on bad input, std::runtime_error on a write error. */
ConvertSummary convertRinexToRawlog(const std::string& roverPath, const std::string& basePath,
                                    const std::vector<std::string>& navPaths, const std::string& outPath);

/** Rawlog -> one RINEX 3.04 observation file per station in `outDir` (created if missing), named
 *  `<sensorLabel lowercase>.obs` (rover.obs, base.obs). Navigation data is not written back (the
 *  project has no RINEX navigation writer). Each station needs a CObservationGnssHeader before
 *  its first epoch (InputError otherwise). Returns the paths written. */
std::vector<std::string> convertRawlogToRinex(const std::string& rawlogPath, const std::string& outDir,
                                              ConvertSummary* summary = nullptr);

}  // namespace gss::obs
