#pragma once
/** @file rinex_obs.h
 *  Streaming RINEX observation reader, versions 2.10/2.11, 3.01-3.05 and 4.00, plain, gzip or
 *  Hatanaka-compressed. One epoch in memory at a time; the epoch's vectors are reused, so reading
 *  does not allocate per epoch. How doubtful input is handled (error or counted warning) is listed
 *  at the top of rinex_obs.cpp. */
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/epoch_source.h"
#include "gss/gnss/error.h"
#include "gss/gnss/line_reader.h"
#include "gss/gnss/observation.h"

namespace gss::gnss {

/** `SYS / PHASE SHIFT`: a phase correction [cycles] applied by the RINEX writer to one signal. */
struct PhaseShift {
  GnssSystem sys = GnssSystem::GPS;
  std::string obsType;       ///< RINEX 3 type, e.g. "L2X"
  double shift_cyc = 0.0;
  std::vector<SatId> sats;   ///< empty: all satellites of the system
};

/** The header records of an observation file that processing uses. */
struct RinexObsHeader {
  double version = 0.0;
  char satelliteSystem = 'G';  ///< 'G','R','E','C','J','S','I' or 'M' (mixed)
  std::string programName, runBy, date;
  std::string markerName, markerNumber, markerType;
  std::string observer, agency;
  std::string receiverNumber, receiverType, receiverVersion;
  std::string antennaNumber, antennaType;
  bool hasApproxPosition = false;
  Eigen::Vector3d approxPosition_m = Eigen::Vector3d::Zero();  ///< ECEF
  Eigen::Vector3d antennaDeltaHen_m = Eigen::Vector3d::Zero();   ///< up, east, north
  /** RINEX 3 observation types per system, in file order. BeiDou band '1' of 3.01-3.03 files is
   *  stored as today's '2' (B1I). RINEX 2 files: the types of rinex2ObsTypes that have a RINEX 3
   *  equivalent (rinex2ToRinex3Type), for every system of a mixed file, else for its one system. */
  std::array<std::vector<std::string>, kNumSystems> obsTypes;
  /** RINEX 2 only: the original `# / TYPES OF OBSERV` list. */
  std::vector<std::string> rinex2ObsTypes;
  std::map<SatId, int> glonassChannels;  ///< GLONASS SLOT / FRQ #
  std::vector<PhaseShift> phaseShifts;
  double interval_s = 0.0;  ///< 0 when not given
  bool hasTimeOfFirstObs = false;
  CalendarTime timeOfFirstObs;
  /** Time system of the epoch tags (TIME OF FIRST OBS; when blank, the single system's own, GPS
   *  for mixed files). The reader converts every tag to GPST. */
  TimeSystem timeSystem = TimeSystem::GPS;
  int leapSeconds = -1;                     ///< -1 when not given
  std::string signalStrengthUnit;
  std::vector<std::string> comments;
  /** The header lines verbatim, for writers and converters (records of later header events,
   *  epoch flags 2-5, are applied to the fields above but not appended here). */
  std::vector<std::string> lines;
};

/** Reads an observation file epoch by epoch. */
class RinexObsReader : public EpochSource {
 public:
  /** Opens and reads the header; throws InputError (file, line, problem). */
  explicit RinexObsReader(const std::string& path);
  explicit RinexObsReader(std::unique_ptr<LineReader> source);
  ~RinexObsReader() override;

  const RinexObsHeader& header() const override { return header_; }
  /** Next epoch with observations (flags 0, 1, 6) into `epoch`, reusing its storage. Header
   *  events (flags 2-5) are applied to header() and skipped. Flag 6 (cycle-slip records) comes as
   *  its own epoch with flag CycleSlipRecords, usually at the time of the epoch before it. Returns
   *  false at end of file; throws InputError on invalid content. Epochs (flags 0, 1) with a time
   *  tag not after the previous one are skipped with a counted warning. */
  bool next(ObservationEpoch& epoch) override;
  /** Skippable problems met so far (garbage lines, duplicated epochs, unknown systems, ...). */
  const WarningCounter& warnings() const override { return warnings_; }
  const std::string& fileName() const override;
  std::size_t epochsRead() const { return epochsRead_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RinexObsHeader header_;
  WarningCounter warnings_;
  std::size_t epochsRead_ = 0;
};

}  // namespace gss::gnss
