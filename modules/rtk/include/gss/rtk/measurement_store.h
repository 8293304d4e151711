#pragma once
/** @file measurement_store.h
 *  Rover-base observations of a whole session paired by satellite and frequency slot, with the
 *  satellite states at each receiver's transmission time and the base's zero-difference residuals
 *  (the base position is known), flat in two vectors so forward and backward passes read the same
 *  prepared data without re-reading files. 216 bytes per satellite and epoch (RTKLIB keeps a rover
 *  and a base obsd_t of about 100 bytes each per satellite and epoch, plus its own state): nothing
 *  derivable is stored (wavelengths and frequencies come from system, slot and GLONASS channel),
 *  and the arc bookkeeping of a slot packs into one 32-bit word. */
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/observation.h"
#include "gss/gnss/satellite.h"
#include "gss/gnss/time.h"
#include "gss/rtk/rtk_options.h"

namespace gss::rtk {

/** Why an ambiguity arc started (bit set; several causes may coincide). */
enum SlipCause : uint8_t {
  kArcFirst = 1,        ///< first observation of the satellite-frequency
  kArcGap = 2,          ///< outage longer than maxOutage_epochs
  kArcLli = 4,          ///< loss-of-lock indicator (rover or base)
  kArcGeometryFree = 8, ///< jump of the SD geometry-free combination
  kArcMw = 16,          ///< Melbourne-Wubbena deviation
  kArcDoppler = 32,     ///< phase step disagrees with the integrated Doppler
  kArcGeometryFreeWindow = 64,  ///< step between the SD geometry-free means of the epochs before and after
};

/** One frequency slot of one satellite at one epoch (40 bytes). Phase and code stay double: phase
 *  in cycles needs 1e-3 of 1e8, the base residuals carry the base clock (up to 3e5 m) to mm. */
struct SlotObservation {
  static constexpr uint32_t kMaxArcId = (1u << 24) - 1;  ///< arc ids are 24-bit

  SlotObservation() : arcId(0), arcStartCause(0), lli(0) {}
  double roverPhase_cyc = gnss::kNoValue;
  double roverCode_m = gnss::kNoValue;
  double basePhaseResidual_m = gnss::kNoValue;  ///< lambda*Phi_b - model_b (geometry, sat clock, trop, -iono)
  double baseCodeResidual_m = gnss::kNoValue;   ///< P_b - model_b (+iono)
  float roverDoppler_Hz = 0;                    ///< 0 when absent
  uint32_t arcId : 24;                          ///< filled by the slip detector (0 = no usable phase)
  uint32_t arcStartCause : 7;                   ///< SlipCause bits when this epoch starts a new arc
  uint32_t lli : 1;                             ///< rover | base LLI bit 0
  bool hasPhase() const { return gnss::hasValue(roverPhase_cyc) && gnss::hasValue(basePhaseResidual_m); }
  bool hasCode() const { return gnss::hasValue(roverCode_m) && gnss::hasValue(baseCodeResidual_m); }
};

/** Carrier frequency of frequency slot `slot` of a system (GLONASS: of its FDMA channel), 0 if the
 *  slot has no band; the same value as gnss::carrierFrequency_Hz(sys, bandOfSlot(sys, slot), k). */
double slotFrequency_Hz(gnss::GnssSystem sys, int slot, int glonassChannel);
/** c / slotFrequency_Hz (0 if no band). */
double slotWavelength_m(gnss::GnssSystem sys, int slot, int glonassChannel);

/** One satellite seen by both receivers at one epoch. */
struct SatelliteRecord {
  gnss::SatId sat;
  int8_t glonassChannel = 0;
  uint8_t roverCn0_dBHz = 0;  ///< rover C/N0 of its first slot with a signal, whole dB-Hz (0: none)
  /** How far roverCn0_dBHz falls below the epoch's strongest satellite once both are referred to the
   *  zenith [whole dB] (assignCn0Deficits; 0 without a C/N0). */
  uint8_t roverCn0Deficit_dB = 0;
  float az_rad = 0, el_rad = 0;                           ///< at the rover's SPP position
  Eigen::Vector3d satPos_m = Eigen::Vector3d::Zero();      ///< at the rover's transmission time (its ECEF frame)
  double satClock_s = 0;                                   ///< at the rover's transmission time
  Eigen::Vector3d satVel_mps = Eigen::Vector3d::Zero();    ///< at the rover's transmission time (Doppler rows)
  double satClockDrift_sps = 0;                            ///< at the rover's transmission time
  double tropo_m = 0;                                      ///< rover slant troposphere (Saastamoinen) at SPP position
  double ionoL1_m = 0;                                     ///< rover broadcast iono on 1575.42 MHz, scaled by (f1/f)^2
  SlotObservation slot[kMaxFreqSlots];

  /** Carrier frequency and wavelength of slot f (derived, not stored). */
  double freq_Hz(int f) const { return slotFrequency_Hz(sat.sys, f, glonassChannel); }
  double wavelength_m(int f) const { return slotWavelength_m(sat.sys, f, glonassChannel); }
};

/** One rover epoch with its matched base epoch. */
struct EpochRecord {
  gnss::GpsTime time;          ///< rover time tag
  gnss::GpsTime solutionTime;  ///< tag - rover clock (SPP): the instant the position refers to
  double baseAge_s = 0;        ///< rover tag - base tag
  Eigen::Vector3d sppPosition_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sppVelocity_mps = Eigen::Vector3d::Zero();
  bool sppOk = false;
  bool sppRedundant = false;  ///< sppOk with >= 1 redundant satellite: a position the residuals verified
  uint32_t firstSat = 0;
  uint16_t numSats = 0;
};

/** Epochs are addressed by their index in the session (0, 1, ...). A batch store holds them all;
 *  a rolling store (the streaming `gss-window`) appends epochs as they are read and forgets those
 *  before a horizon (dropBefore), so `epochs` holds [firstEpoch(), size()) and indices stay global.
 *  Use epoch(e) / begin(e) / end(e) with a session index; `epochs[e]` only when firstEpoch() is 0. */
class MeasurementStore {
 public:
  std::vector<EpochRecord> epochs;    ///< session epochs firstEpoch() .. size() - 1
  std::vector<SatelliteRecord> sats;  ///< their records; EpochRecord::firstSat indexes this vector
  Eigen::Vector3d basePosition_m = Eigen::Vector3d::Zero();
  int numFrequencies = 2;

  /** One past the newest session index (the number of epochs of a batch store). */
  std::size_t size() const { return dropped_ + epochs.size(); }
  /** Session index of the oldest epoch held. */
  std::size_t firstEpoch() const { return dropped_; }
  const EpochRecord& epoch(std::size_t e) const { return epochs[e - dropped_]; }
  SatelliteRecord* begin(std::size_t e) { return sats.data() + epoch(e).firstSat; }
  SatelliteRecord* end(std::size_t e) { return sats.data() + epoch(e).firstSat + epoch(e).numSats; }
  const SatelliteRecord* begin(std::size_t e) const { return sats.data() + epoch(e).firstSat; }
  const SatelliteRecord* end(std::size_t e) const { return sats.data() + epoch(e).firstSat + epoch(e).numSats; }
  /** The record of `sat` in epoch `e`, or nullptr. */
  const SatelliteRecord* find(std::size_t e, gnss::SatId sat) const {
    for (const SatelliteRecord* s = begin(e); s != end(e); ++s)
      if (s->sat == sat) return s;
    return nullptr;
  }
  SatelliteRecord* find(std::size_t e, gnss::SatId sat) {
    return const_cast<SatelliteRecord*>(static_cast<const MeasurementStore&>(*this).find(e, sat));
  }
  std::size_t bytesUsed() const { return epochs.capacity() * sizeof(EpochRecord) + sats.capacity() * sizeof(SatelliteRecord); }

  /** Appends epoch `rec` with records [first, last) as session index size(). */
  void append(const EpochRecord& rec, const SatelliteRecord* first, const SatelliteRecord* last);
  /** Forgets the epochs before session index `e`. Compacts (moves the rest to the front) only once
   *  the forgotten part is at least as long as the part kept and kMinDrop epochs: amortised O(1)
   *  per epoch, and the vectors' capacity is reused (no reallocation once the horizon is reached). */
  void dropBefore(std::size_t e);

 private:
  static constexpr std::size_t kMinDrop = 64;
  std::size_t dropped_ = 0;  ///< session index of epochs[0]
};

/** The band digit of frequency slot `slot` for a system (RTKLIB 2.4.3's slot convention: GPS/QZSS
 *  L1 L2 L5, Galileo E1 E5b E5a, BeiDou B1I B2I B3, GLONASS G1 G2 G3); 0 if none. */
char bandOfSlot(gnss::GnssSystem sys, int slot);
/** Tracking attributes of a band in order of preference: one attribute per receiver and band is
 *  paired with the other receiver's by band (e.g. Septentrio L1C with Trimble L1X); constant
 *  attribute offsets then cancel in the double difference. */
const char* attributePreference(gnss::GnssSystem sys, char band);
/** The preferred signal of `band` with a phase (or, lacking any phase, a code), or nullptr. */
const gnss::SignalObservation* selectBandSignal(const gnss::ObservationEpoch& ep, const gnss::SatelliteObservation& s,
                                                char band);

}  // namespace gss::rtk
