#pragma once
/** @file measurement_builder.h
 *  Reads rover and base observation files once and fills a MeasurementStore: rover SPP (position,
 *  receiver clock), base epoch matching by time (latest base tag not after the rover tag, within
 *  maxBaseAge_s), signal pairing by band, satellite states at each receiver's own transmission time
 *  t_tx = tag - P/c - dt_sat (so receiver clock jumps in the tags, e.g. GEONET 2005, stay consistent
 *  with the observables: geometry, code and phase all refer to the same receiver clock, which then
 *  cancels between satellites), and the base's zero-difference residuals. */
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/atmosphere.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/error.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/gnss/spp.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/rtk_options.h"

namespace gss::rtk {

struct BuildStats {
  std::size_t roverEpochs = 0, pairedEpochs = 0, noBase = 0, baseTooOld = 0, sppFailed = 0;
};

class MeasurementBuilder {
 public:
  MeasurementBuilder(const RtkOptions& opt, const gnss::EphemerisStore& eph, const Eigen::Vector3d& basePosition_m);
  /** Reads both files to the end into `out` (cleared first), epoch by epoch as readEpoch. Throws
   *  gnss::InputError on bad input. `progress` (optional) is called with the number of rover epochs
   *  read so far. */
  void build(gnss::EpochSource& rover, gnss::EpochSource& base, MeasurementStore& out,
             const std::function<void(std::size_t)>& progress = {});
  /** Starts reading a session epoch by epoch into `out` (cleared; a rolling store may then drop). */
  void start(MeasurementStore& out);
  /** Reads rover epochs until one pairs with the base and appends it to `out` (the streaming
   *  `gss-window`); false at the end of the rover file. */
  bool readEpoch(gnss::EpochSource& rover, gnss::EpochSource& base, MeasurementStore& out);
  const BuildStats& stats() const { return stats_; }
  gnss::WarningCounter& warnings() { return warnings_; }

 private:
  /** Base residuals of one satellite and slot, cached per base epoch by SatId::denseIndex. */
  struct BaseSat {
    bool present = false;
    int8_t glonassChannel = 0;
    double phaseResidual_m[kMaxFreqSlots], codeResidual_m[kMaxFreqSlots];
    uint8_t lli[kMaxFreqSlots];
  };
  /** Satellite records appended in fixed-size chunks mapped straight from the OS, then copied
   *  into one exact-size vector chunk by chunk, each chunk unmapped once copied. A growing
   *  std::vector copies itself at every doubling (old and new buffer resident together), and
   *  heap-allocated chunks need not return to the OS when freed; this peaks at the store plus one
   *  chunk. */
  class RecordChunks {
   public:
    RecordChunks() = default;
    ~RecordChunks() { clear(); }
    RecordChunks(const RecordChunks&) = delete;
    RecordChunks& operator=(const RecordChunks&) = delete;
    void clear();
    void push_back(const SatelliteRecord& r);
    std::size_t size() const { return size_; }
    /** Appends everything to `out` (reserved once to the exact size) and unmaps the chunks. */
    void moveInto(std::vector<SatelliteRecord>& out);

   private:
    static constexpr std::size_t kChunkBytes = std::size_t(2) << 20;
    static constexpr std::size_t kChunkRecords = kChunkBytes / sizeof(SatelliteRecord);
    std::vector<SatelliteRecord*> chunks_;
    std::size_t size_ = 0;  ///< records in all chunks; the last one holds size_ - (n - 1) kChunkRecords
  };

  void prepareBase(const gnss::ObservationEpoch& base, const gnss::RinexObsHeader& header);
  /** The next rover epoch paired with the base into epoch_ and epochSats_; false at the end. */
  bool readPaired(gnss::EpochSource& rover, gnss::EpochSource& base);
  void addRoverEpoch(const gnss::ObservationEpoch& rover, const gnss::RinexObsHeader& header,
                     const gnss::ObservationEpoch& base);
  int glonassChannel(gnss::SatId sat, const gnss::SatelliteObservation& so, const gnss::RinexObsHeader& h) const;
  double ionoL1_m(gnss::SatId sat, const gnss::Geodetic& geo, const gnss::AzEl& azel, const gnss::GpsTime& t) const;

  RtkOptions opt_;
  const gnss::EphemerisStore& eph_;
  Eigen::Vector3d basePos_m_;
  gnss::Geodetic baseGeo_;
  gnss::BroadcastIonosphere iono_;
  gnss::SppSolver spp_;
  Eigen::Vector3d sppGuess_m_ = Eigen::Vector3d::Zero();
  std::vector<BaseSat> baseSats_;
  RecordChunks pending_;  ///< the batch store's satellite records while reading
  // Reading state: the rover epoch, the latest base epoch not after it and the one after.
  gnss::ObservationEpoch roverEp_, baseCur_, baseNext_;
  bool haveCur_ = false, haveNext_ = false, baseEnd_ = false;
  EpochRecord epoch_;                          ///< the epoch just paired (firstSat unset)
  std::vector<SatelliteRecord> epochSats_;     ///< its records (capacity reused)
  BuildStats stats_;
  gnss::WarningCounter warnings_;
};

}  // namespace gss::rtk
