#pragma once
/** @file receiver_simulator.h
 *  Observations of one receiver, epoch by epoch (nothing kept but per-arc states):
 *
 *    P_b = rho + c (dt_r - dt^s - gd_b) + T + I_b + m_P + e_P
 *    L_b = (rho + c (dt_r - dt^s) + T - I_b + m_L + e_L + x_nlos) / lambda_b + N_b
 *    D_b = -(d rho/dt + c (d dt_r/dt - d dt^s/dt)) / lambda_b + e_D
 *
 *  rho: geometric range with the emission time solved by iteration (t_tx = t_rx - rho/c) and the
 *  Earth rotation during travel (geometricRangeSagnac_m); t_rx = tag - dt_r is the true reception
 *  time, when the antenna is where the trajectory puts it. dt^s: broadcast satellite clock with the
 *  relativistic term, gd_b: broadcast group delay of the band. T: Saastamoinen at the receiver
 *  plus a zenith residual growing with the distance from the base (mapped 1/sin el). I_b: the
 *  broadcast Klobuchar delay (times iono_scale) plus a residual gradient (mm per km of distance
 *  from the base, Klobuchar obliquity), scaled (f1/f_b)^2. m: first-order Gauss-Markov multipath,
 *  e: white noise, both elevation-dependent, larger inside a canyon. x_nlos: excess path of a
 *  reflected signal (added to code and phase alike). N_b: a random integer per arc; a new arc
 *  starts after every loss of lock (LLI bit 0 set on its first phase). Slips add n cycles to N
 *  (optionally the same n on every band, which widelane and geometry-free tests barely see).
 *
 *  GLONASS FDMA: lambda_b and the (f1/f_b)^2 of the ionosphere use the satellite's own frequency
 *  (G1 = 1602 + 0.5625 k MHz, G2 = 1246 + 0.4375 k MHz, k = frequency channel of its broadcast
 *  record; a satellite without a channel is not simulated). No inter-frequency (channel) biases:
 *  a simulated receiver is ideal, so GLONASS ambiguities are integers like the others. GLONASS
 *  satellites draw noise and ambiguities from their own random streams, so adding R to a run leaves
 *  the other systems' observations unchanged (faults pick among all tracked satellites, though). */
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/atmosphere.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/observation.h"
#include "gss/sim/fault_log.h"
#include "gss/sim/random.h"
#include "gss/sim/trajectory.h"
#include "gss/sim/urban_canyon.h"

namespace gss::sim {

/** The signals simulated per system (RINEX 3 band + attribute), e.g. GPS 1C, 2W. */
struct SignalSet {
  std::array<std::vector<gnss::SignalCode>, gnss::kNumSystems> codes;
  gnss::SystemMask systems = 0;
  std::size_t maxPerSystem() const;
};

struct NoiseSettings {
  double codeZenith_m = 0.25;        ///< white code noise at zenith; sigma(el) = s sqrt((1 + 1/sin^2 el)/2)
  double phaseZenith_m = 0.0015;     ///< white phase noise at zenith
  double dopplerZenith_Hz = 0.03;
  double codeMultipath_m = 0.15;     ///< Gauss-Markov multipath at zenith, same elevation law
  double phaseMultipath_m = 0.0015;
  double multipathTau_s = 30;        ///< correlation time
  double cn0Zenith_dBHz = 49, cn0Horizon_dBHz = 37;
};

struct CanyonErrorSettings {
  double codeNoise_m = 0.8;       ///< white code noise floor inside a canyon
  double phaseNoise_m = 0.010;    ///< white phase noise floor inside a canyon
  double codeMultipath_m = 0.8;   ///< Gauss-Markov code multipath inside a canyon
  double phaseMultipath_m = 0.012;
  double multipathTau_s = 8;
  double dopplerFactor = 3;       ///< Doppler noise multiplier inside a canyon
  double cn0Drop_dB = 6, nlosCn0Drop_dB = 9;
  double lockLossPerSatPerS = 0.01;  ///< per satellite per second inside a canyon
};

struct FaultSettings {
  double lockLossPerSatPerS = 0;     ///< in the open
  double reacquireMin_s = 1, reacquireMax_s = 4;
  double slipsPerHour = 0;           ///< slips on a random tracked satellite, all its bands
  double slipLliFraction = 0.5;      ///< share of slips flagged with LLI
  bool slipSameCyclesAllBands = true;
  int slipMaxCycles = 5;
  double outliersPerHour = 0;        ///< code outliers on a random signal
  double outlierMin_m = 10, outlierMax_m = 80;
};

struct ClockSettings {
  double offset_s = 0;        ///< at the start
  double drift_sps = 0;
  double randomWalk_sps = 0;  ///< random walk of the frequency, [s/s per sqrt(s)]
  bool millisecondJumps = false;  ///< steer |dt_r| below 0.5 ms by 1 ms jumps (code and phase)
};

struct AtmosphereSettings {
  double ionoScale = 1.0;              ///< true ionosphere = scale x broadcast Klobuchar + gradient
  double ionoGradient_mmPerKm = 0.0;   ///< zenith L1 delay residual per km from the base
  double tropoGradient_mmPerKm = 0.0;  ///< zenith tropospheric residual per km from the base
  double gradientAzimuth_rad = 0.0;    ///< direction in which the residuals grow
};

struct ReceiverSettings {
  std::string name = "rover";
  NoiseSettings noise;
  CanyonErrorSettings canyon;
  FaultSettings faults;
  ClockSettings clock;
  double elevationMask_rad = 5.0 * 3.14159265358979 / 180.0;  ///< tracking mask
};

/** Where the receiver is: in the open (canyon == nullptr) or in a street canyon. */
struct EpochEnvironment {
  const StreetCanyon* canyon = nullptr;
  double alongTrack_m = 0;
};

struct EpochCounts {
  int tracked = 0, clear = 0, reflected = 0, blocked = 0;
  int trackedAbove15 = 0;  ///< tracked with phase at el >= 15 deg (what rnx2rtkp -m 15 uses)
};

class ReceiverSimulator {
 public:
  ReceiverSimulator(const gnss::EphemerisStore& eph, const SignalSet& signals, const AtmosphereSettings& atmo,
                    const Eigen::Vector3d& baseEcef_m, const ReceiverSettings& settings, uint64_t seed,
                    uint64_t receiverId);

  /** Observations at receiver time tag `tag` (dt_s since the previous call, 0 at the first). The
   *  antenna state used (at the true reception time) goes to `truth`. False when no satellite is
   *  tracked. */
  bool simulate(const gnss::GpsTime& tag, double dt_s, const Trajectory& traj, const EpochEnvironment& env,
                FaultLog& log, gnss::ObservationEpoch& out, TrajectoryState& truth);
  /** Every arc ends (outage): the next observations start new arcs with new ambiguities. */
  void loseAllLocks();
  const EpochCounts& counts() const { return counts_; }
  double clockOffset_s() const { return clockOffset_s_; }

  /** The true slant ionospheric delay [m] (code; phase has the opposite sign). */
  double ionosphere_m(gnss::GnssSystem sys, double freq_Hz, const gnss::Geodetic& rx, const Eigen::Vector3d& rxEcef,
                      const gnss::AzEl& azel, const gnss::GpsTime& t) const;
  /** The true slant tropospheric delay [m]. */
  double troposphere_m(const gnss::Geodetic& rx, const Eigen::Vector3d& rxEcef, double el_rad) const;

 private:
  struct Arc {
    bool active = false;
    double ambiguity_cyc = 0;
    GaussMarkov codeMp, phaseMp;
    bool newArc = true;
    double lastAtmosphere_m = 0;  ///< T - I of the previous epoch (Doppler gets its rate)
    bool haveLast = false;
  };
  struct SatTrack {
    double lostUntil_s = -1e300;
    bool reflected = false;
  };
  struct PendingOutlier {
    gnss::SatId sat;
    std::size_t signal = 0;
    double offset_m = 0;
  };
  void advanceClock(double dt_s);
  void drawFaultEvents(const gnss::GpsTime& tag, double dt_s, FaultLog& log);
  void endArcs(gnss::SatId sat);
  double gradientDistance_m(const Eigen::Vector3d& rxEcef) const;

  const gnss::EphemerisStore& eph_;
  SignalSet signals_;
  AtmosphereSettings atmo_;
  Eigen::Vector3d base_m_;
  Eigen::Matrix3d baseEnu_;
  ReceiverSettings s_;
  gnss::BroadcastIonosphere iono_;
  std::vector<gnss::SatId> candidates_;
  std::size_t slotsPerSat_;
  std::vector<Arc> arcs_;
  std::vector<SatTrack> sats_;
  std::vector<gnss::SatId> lastTracked_;
  std::vector<PendingOutlier> outliers_;
  RandomStream noiseRng_, faultRng_, ambRng_;
  RandomStream glonassNoiseRng_, glonassAmbRng_;  ///< GLONASS noise and ambiguities (own streams)
  std::vector<int8_t> glonassChannel_;            ///< FDMA channel by SatId::denseIndex
  double clockOffset_s_, clockDrift_sps_;
  double elapsed_s_ = 0;
  EpochCounts counts_;
};

}  // namespace gss::sim
