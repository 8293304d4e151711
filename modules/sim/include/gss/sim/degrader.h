#pragma once
/** @file degrader.h
 *  Makes a REAL rover recording hard: reads a RINEX observation file epoch by epoch and, with the
 *  rover's truth trajectory and broadcast orbits (for satellite azimuth/elevation and the heading),
 *  applies the same street-canyon model as the simulator inside canyon windows (masking by the
 *  buildings, NLOS excess path on code and phase, extra multipath and noise, frequent losses of
 *  lock that restart the phase with a new integer offset and LLI), plus slips with and without
 *  LLI (same cycles on every band by default), code outliers and outages everywhere. Writes a
 *  RINEX 3.04 file and the fault list (faults.csv, never read by solvers). Streaming. */
#include <cstdint>
#include <map>
#include <string>

#include "gss/gnss/ephemeris_store.h"
#include "gss/sim/fault_log.h"
#include "gss/sim/receiver_simulator.h"
#include "gss/sim/scenario_settings.h"
#include "gss/sim/trajectory.h"
#include "gss/sim/urban_canyon.h"

namespace gss::sim {

struct DegraderSettings {
  CanyonSettings canyon;
  CanyonErrorSettings errors;
  FaultSettings faults;
  OutageSettings outages;
  int maxSatsInCanyon = 0;  ///< > 0: keep at most this many (highest) satellites inside a canyon
  uint64_t seed = 1;
};

/** Reads degrader settings ([canyon], [faults], canyon.max_sats, scenario.seed) from a config. */
DegraderSettings degraderSettingsFromConfig(const ScenarioConfig& cfg);

struct DegraderStats {
  std::size_t epochsIn = 0, epochsOut = 0, epochsWithoutTruth = 0, canyonEpochs = 0;
  double medianSatsIn = 0, medianSatsOut = 0, medianSatsOutCanyon = 0;
  std::size_t slips = 0, lockLosses = 0, outliers = 0, outages = 0;
};

class Degrader {
 public:
  Degrader(const gnss::EphemerisStore& eph, const Trajectory& truth, const DegraderSettings& s);
  /** Throws gnss::InputError for a bad input file, std::runtime_error for output errors. */
  DegraderStats run(const std::string& inObs, const std::string& outObs, FaultLog& log);

 private:
  struct SignalState {
    double phaseOffset_cyc = 0;  ///< accumulated new-arc offsets and slips
    bool lliPending = false;
    GaussMarkov codeMp, phaseMp;
  };
  struct SatState {
    double lostUntil_s = -1e300;
    bool wasTracked = false;
    bool wasReflected = false;
  };
  SignalState& signalState(gnss::SatId sat, gnss::SignalCode code);
  void restartArcs(gnss::SatId sat);

  const gnss::EphemerisStore& eph_;
  const Trajectory& truth_;
  DegraderSettings s_;
  RandomStream noiseRng_, faultRng_, ambRng_;
  std::map<uint32_t, SignalState> signals_;
  std::map<int, SatState> sats_;
};

}  // namespace gss::sim
