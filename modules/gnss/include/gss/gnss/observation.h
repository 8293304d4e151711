#pragma once
/** @file observation.h
 *  Decoded receiver observations of one epoch. The layout is flat (one vector of satellites, one of
 *  signals, each satellite naming its range of signals) so that a reader can reuse one
 *  `ObservationEpoch` for a whole file without per-epoch heap allocation. */
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "gss/gnss/satellite.h"
#include "gss/gnss/signal.h"
#include "gss/gnss/time.h"

namespace gss::gnss {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();
inline bool hasValue(double v) { return !std::isnan(v); }

/** Loss-of-lock indicator bits (RINEX 3 section 5.7). */
enum LliBits : uint8_t { kLliSlip = 1, kLliHalfCycle = 2, kLliBoc = 4 };

/** One tracked signal of one satellite: the C, L, D and S observations of a band+attribute. */
struct SignalObservation {
  SignalCode code;
  double pseudorange_m = kNoValue;
  double carrierPhase_cyc = kNoValue;
  double doppler_Hz = kNoValue;
  double cn0_dBHz = kNoValue;
  uint8_t lli = 0;  ///< LLI of the phase observation (bit 0 slip, bit 1 half-cycle ambiguity)
  uint8_t ssi = 0;  ///< signal strength digit of the phase (or code when no phase), 0 unknown
};

/** The signals of one satellite: `signals[firstSignal, firstSignal+numSignals)` of its epoch. */
struct SatelliteObservation {
  SatId sat;
  uint16_t firstSignal = 0;
  uint16_t numSignals = 0;
  int8_t glonassChannel = 0;  ///< FDMA channel k (GLONASS only; 0 when unknown)
  bool glonassChannelKnown = false;
};

/** RINEX epoch flags. */
enum class EpochFlag : uint8_t {
  Ok = 0, PowerFailure = 1, StartMoving = 2, NewSite = 3, HeaderInfo = 4, ExternalEvent = 5, CycleSlipRecords = 6
};

/** All observations of one receiver at one epoch. */
struct ObservationEpoch {
  GpsTime time;                     ///< receiver time tag, GPST
  EpochFlag flag = EpochFlag::Ok;
  double receiverClockOffset_s = kNoValue;
  std::vector<SatelliteObservation> satellites;
  std::vector<SignalObservation> signals;

  void clear() { satellites.clear(); signals.clear(); flag = EpochFlag::Ok; receiverClockOffset_s = kNoValue; }
  const SignalObservation* begin(const SatelliteObservation& s) const { return signals.data() + s.firstSignal; }
  const SignalObservation* end(const SatelliteObservation& s) const { return signals.data() + s.firstSignal + s.numSignals; }
  /** The satellite's signal with this code, or nullptr. */
  const SignalObservation* find(const SatelliteObservation& s, SignalCode code) const {
    for (auto* p = begin(s); p != end(s); ++p)
      if (p->code == code) return p;
    return nullptr;
  }
  const SatelliteObservation* find(SatId sat) const {
    for (const auto& s : satellites)
      if (s.sat == sat) return &s;
    return nullptr;
  }
};

}  // namespace gss::gnss
