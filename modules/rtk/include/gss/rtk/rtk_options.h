#pragma once
/** @file rtk_options.h
 *  Options of the RTK Kalman filter (forward, backward, combined). One plain struct handed to the
 *  filter by its owner (no global option state). Defaults are the measured best on the shared data
 *  (see doc/filter.md); RTKLIB's names are given where an option has an RTKLIB counterpart. */
#include "gss/gnss/constants.h"
#include "gss/gnss/satellite.h"

namespace gss::rtk {

constexpr int kMaxFreqSlots = 3;  ///< frequency slots: 0 = L1/E1/B1I/G1, 1 = L2/E5b/B2I/G2, 2 = L5/E5a/B3

enum class ArMode : uint8_t { Off, Continuous, Instantaneous, FixAndHold };
const char* toString(ArMode m);
bool parseArMode(const char* text, ArMode& out);

enum class PositionModel : uint8_t {
  Kinematic,  ///< position/velocity with white-acceleration noise (dynamics on) or re-initialised per epoch
  Static,     ///< constant position
};

struct RtkOptions {
  // ---- measurements
  gnss::SystemMask systems = gnss::systemBit(gnss::GnssSystem::GPS) | gnss::systemBit(gnss::GnssSystem::Galileo) |
                             gnss::systemBit(gnss::GnssSystem::QZSS) | gnss::systemBit(gnss::GnssSystem::BeiDou);
  int numFrequencies = 2;                          ///< 1: L1, 2: L1+L2, 3: L1+L2+L5
  gnss::SatelliteSet excludedSatellites;           ///< never used, by rover or base (RTKLIB pos1-exclsats)
  double elevationMask_rad = 15.0 * gnss::kDegToRad;
  double phaseErrorA_m = 0.003, phaseErrorB_m = 0.003;  ///< phase sigma^2 = a^2 + b^2 / sin^2(el) (per receiver)
  double codePhaseRatio = 300.0;                    ///< code sigma / phase sigma (RTKLIB eratio)
  /** Code ratio after the first codeRatioInitEpochs epochs of the filter (codePhaseRatio before):
   *  canyon code errors are correlated over tens of seconds, so averaging them as white noise makes
   *  the float solution follow NLOS code; a fresh filter still converges on code. <= codePhaseRatio: off. */
  double codePhaseRatioConverged = 3000.0;
  /** The converged code ratio until a pass forms its first Doppler row (RtkFilter::codeRatio): the
   *  argument for codePhaseRatioConverged is that Doppler and phase carry the position; without
   *  Doppler, where canyon slips cut the arcs, only code holds it. <= 0: codePhaseRatioConverged. */
  double codePhaseRatioWithoutDoppler = 1000.0;
  int codeRatioInitEpochs = 3;
  double glonassErrorFactor = 1.5;
  /** C/N0 term of the rover's phase variance (after RTKLIB-EX stats-errsnr / snrmax; our own form): + c^2
   *  10^((snrMax - C/N0) / 10) when C/N0 < snrMax [m^2]; c = 0: off. A reflected (NLOS) signal
   *  arrives weaker than the direct ones of its epoch, and its code and phase carry the excess path. */
  double snrErrorFactor_m = 0.0;
  double snrMax_dBHz = 50.0;
  /** Relative C/N0 model (sdPhaseVariance_m2, assignCn0Deficits): phase and code variances x
   *  10^(w max(0, d - cn0DeficitFree_dB) / 10) for a rover C/N0 d dB below the epoch's strongest
   *  satellite, both referred to the zenith with cn0ElevationSlope_dB (1 - sin el). A reflected
   *  signal is weaker than the direct ones of its epoch (the simulator: 9 dB), and its code and phase
   *  carry the excess path; the free band keeps clean data's spread of a few dB at the elevation
   *  model. w = 0: off (the filter's default; the graph's weight is GssmOptions::cn0DeficitWeight). */
  double cn0DeficitWeight = 0.0;  ///< the filter's; the graph has its own (GssmOptions::cn0DeficitWeight, 1)
  double cn0DeficitFree_dB = 4.0;
  double cn0ElevationSlope_dB = 12.0;
  /** Broadcast Klobuchar, differenced. Off by default: on the real 5 km Fujisawa pair it biased the
   *  fixed position by 3 mm east (0.35 vs 0.16 cm H RMS); it only helps on the Spirent run, whose
   *  simulated ionosphere is Klobuchar itself. */
  bool useIonosphere = false;
  bool useTroposphere = true;  ///< Saastamoinen, differenced
  double troposphereHumidity = 0.0;  ///< standard-atmosphere humidity; 0 = hydrostatic only (measured best, as RTKLIB)
  double maxBaseAge_s = 30.0;  ///< max |t_rover - t_base| for a base epoch to be used (RTKLIB maxage)
  double maxInnovationPhase_m = 5.0;   ///< innovation gate for DD phase
  double maxInnovationCode_m = 30.0;   ///< innovation gate for DD code
  /** The code gate widens to this many sigmas of the DD's predicted position uncertainty,
   *  sqrt(h^T P_pos h) (h the DD's line-of-sight difference): after an outage bridged by the
   *  dynamics model the prediction may be far off and honestly uncertain, and a fixed gate would
   *  reject every code DD from then on (and the graph would inherit the rejections and a prior at
   *  the drifted prediction); 0 = the fixed gate alone (RTKLIB). */
  double codeGatePositionSigmas = 10.0;
  /** A DD phase row is also gated beyond this many sigmas of its predicted innovation,
   *  sqrt(h P h^T + R) (RtkFilter::phaseInnovationVariance_m2): with three phase DDs of one system
   *  in a canyon the update has no redundancy, and one bad DD (NLOS onset, a slip the detectors
   *  miss) moved the position 11 m at a 0.4 m sigma (canyon s9) that the arcs then held. <= 0: off. */
  double phaseGateSigmas = 8.0;
  /** Lost track: when every DD of an epoch is gated against a prediction that drifted away (an
   *  outage bridged by the dynamics model) and a verified SPP (EpochRecord::sppRedundant; the
   *  filter also starts only from one) is available, the filter restarts from SPP and processes the
   *  epoch again (RTKLIB resets a position whose variance grew too large); without it the gates
   *  reject every later epoch too. */
  bool resetWhenLost = true;
  /** Post-fit test: the DD with the largest |residual| / sigma above this factor is removed and the
   *  update repeated: a phase DD resets its satellite's bias (a slip the detectors missed), a code
   *  DD is dropped for the epoch (multipath, NLOS); 0 = off. */
  double postfitSigmaFactor = 4.0;
  int maxPostfitResets = 4;            ///< removals per epoch (of this test and the innovation test)
  /** Innovation test of the whole update (before the post-fit test): if the normalised innovation
   *  squared v^T S^-1 v exceeds the chi-square quantile of m rows at 1 - this false-alarm
   *  probability, the candidate whose rows, left free, lower it the most (data snooping: one code
   *  row, or one satellite's phase rows of every slot; Doppler rows are none) is removed as the
   *  post-fit test removes one. The post-fit test divides a residual by the row's own sigma, so it
   *  is blind where the update has little redundancy (every arc just restarted: the new biases
   *  absorb the phase residuals while the position moves tens of metres). 0 = off. */
  double innovationTestAlpha = 1e-5;
  /** Robust code weighting against the predicted state: a DD code (or Doppler) row whose innovation
   *  exceeds k sqrt(H P H^T + R) has its variance inflated by (|v| / (k sqrt(S)))^2 (Huber), so NLOS
   *  code cannot pull a phase-connected float solution; 0 = off. */
  double codeRobustK = 0.0;
  /** Per-epoch variance factors of the phase, code and Doppler rows from their innovations:
   *  f = max(1, (sum v^2 - sum h P h^T) / sum R) over the accepted rows of a type (>= 3 rows), capped
   *  at adaptiveMaxFactor; R of that type is scaled by f (canyons: phase noise 4-5x, code 2-3x the
   *  open-sky model, lesson 3). */
  bool adaptiveWeights = false;
  double adaptiveMaxFactor = 100.0;
  /** Sigma [m/s] at zenith of the rover's Doppler as a range rate (sigma^2 = s^2 (1 + 1/sin^2 el) / 2);
   *  between-satellite differences measure the velocity state (dynamics on only); 0 = off. */
  double dopplerSigma_mps = 0.03;
  /** A restarted bias takes the value that zeroes its DD phase innovation at the predicted position
   *  (the reference's bias kept) instead of Phi_sd - P_sd / lambda (NLOS code metres off), when its
   *  group has a reference that was not reset. The sigma stays initialBiasStd_cyc. */
  bool biasInitFromPrediction = false;

  // ---- dynamics and process noise
  PositionModel positionModel = PositionModel::Kinematic;
  bool dynamics = true;               ///< velocity states with white-acceleration noise
  /** Until a pass forms its first Doppler row, the velocity is a Gauss-Markov process with this time
   *  constant [s] instead of a random walk (RtkFilter::predict); <= 0: a random walk always. */
  double velocityTimeConstantWithoutDoppler_s = 5.0;
  double accelNoiseH_mps2 = 1.0;      ///< horizontal acceleration sigma [m/s^2/sqrt(s)] (RTKLIB prnaccelh; 3 before Doppler rows)
  double accelNoiseV_mps2 = 0.3;      ///< vertical (RTKLIB prnaccelv)
  double biasNoise_cyc = 1e-4;        ///< bias random walk [cycles/sqrt(s)] (RTKLIB prn[0])
  double initialBiasStd_cyc = 30.0;   ///< sigma of a new arc's bias around Phi - P/lambda
  double initialPosStd_m = 30.0, initialVelStd_mps = 10.0;
  /** Kinematic with dynamics: when the predicted position sigma (sqrt of the mean of the diagonal)
   *  exceeds this [m], position and velocity restart from a verified SPP of the epoch with this
   *  sigma and initialVelStd_mps (RTKLIB's udpos, VAR_POS = 30^2); the biases stay. 0 = off. */
  double resetPositionSigma_m = 30.0;
  /** The restart only in passes that have not formed a Doppler row: with Doppler the prediction
   *  through an outage stays better than its white-acceleration sigma and than a canyon SPP. */
  bool resetPositionWithoutDopplerOnly = true;
  int maxOutage_epochs = 5;           ///< a gap longer than this ends the arc (RTKLIB maxout)

  // ---- cycle slips
  double slipGeometryFree_m = 0.05;   ///< jump of the SD geometry-free phase (per-epoch median removed)
  double slipMelbourneWubbena_cyc = 5.0;  ///< MW deviation from the arc mean (widelane cycles)
  double slipDoppler_cyc = 1.0;       ///< |phase step + mean Doppler * dt| per second of dt; 0 = off
  /** Session test (not in the streaming gss-window): step of the SD geometry-free phase between the
   *  means of the slipGfWindow_epochs samples before and after an epoch, above slipGfWindowStep_m
   *  and 4 of its sigmas; 0 = off. */
  int slipGfWindow_epochs = 10;
  double slipGfWindowStep_m = 0.03;

  // ---- ambiguity resolution
  ArMode arMode = ArMode::FixAndHold;
  double ratioThreshold = 3.0;
  /** Also require the bootstrapped success rate of the decorrelated float ambiguities (0 = off);
   *  0.999 cut wrong fixes on the degraded Spirent run from 64 to 16 at no cost on clean data. */
  double minSuccessRate = 0.999;
  /** A ratio at or above this accepts the fix whatever the success rate (the first epochs of a
   *  session, where the float covariance is still wide but the geometry is strong). */
  double ratioOverridingSuccessRate = 20.0;
  /** Fix only if the best candidate's squared norm (a - a_int)^T Q_a^-1 (a - a_int), chi-square with
   *  n_a degrees of freedom for a consistent float solution, is below its quantile at this normal
   *  z-score (Wilson-Hilferty; 3.09 = 0.999): a fix far outside the float covariance is a hypothesis
   *  the float solution does not support (NLOS phase, missed slip); 0 = off. */
  double arChiSquareZ = 0.0;
  /** Fix only if the position shift d = r_fix - r_float is consistent with the float covariance:
   *  d^T P_rr^-1 d below this (chi-square, 3 degrees of freedom; 16.3 = 0.999); 0 = off. */
  double arMaxShiftChi2 = 0.0;
  /** Fix only if every phase and code DD of the epoch, evaluated at the fixed state, is within this
   *  many of its sigmas (RTKLIB's valpos of the fixed solution, 4 there); a failing set is retried
   *  without the satellite of the worst phase row. 0 = off. */
  double arFixedResidualSigmaFactor = 4.0;
  int minLockForAr = 0;               ///< epochs of continuous lock before an arc joins AR (5 excludes new arcs; 0 measured best)
  double arElevationMask_rad = 15.0 * gnss::kDegToRad;
  bool glonassAr = false;             ///< GLONASS FDMA ambiguities take part in AR (needs calibrated IFBs)
  bool partialAr = true;              ///< drop satellites in ascending elevation until validation passes
  int maxPartialExclusions = 6;
  int minAmbiguities = 8;             ///< fewer DD ambiguities: no AR (4 let wrong partial fixes through in canyons)
  /** A set with fewer satellites than this besides the references (satellites minus systems: the
   *  geometry's redundancy whatever the frequencies) is fixed only if none of its arcs started less
   *  than arSmallSetMinLock_s ago. Such sets, 6-7 satellites in G+E inside canyons with restarted
   *  arcs (or a pass starting there), fixed wrongly 1 in 5 (doc/filter.md, "Fewer, right fixes"). */
  int arMinDdSatellites = 6;
  double arSmallSetMinLock_s = 10.0;
  double arMaxPosVariance_m2 = 1e9;   ///< no AR while the float position variance (mean of diag) is above (0.25 as RTKLIB-EX costs fixes; off)
  /** Fix-and-hold also holds fixes that partial AR found by dropping satellites. */
  bool holdPartialFixes = false;
  int minFixForHold = 1;              ///< consecutive validated fixes before fix-and-hold constrains the filter (10 before the Doppler rows)
  double holdVariance_cyc2 = 0.001;   ///< variance of the hold pseudo-measurement

  // ---- forward-backward combination
  /** Fixed + float epochs: keep the fix only if d^T (C_float + C_fix)^-1 d <= this (d = fix - other
   *  pass's float; chi-square 3 dof), else smooth the floats; 0 = always keep the fix. */
  double fbkfFixFloatChi2 = 0.0;
  /** Float + float epochs: if d^T (C_f + C_b)^-1 d exceeds this, the pass with the smaller tr(C)
   *  instead of the weighted mean (one pass followed NLOS code with an optimistic covariance); 0 = off. */
  double fbkfFloatFloatChi2 = 0.0;
  /** Float + float epochs of passes with a velocity state: the weighted mean of position and
   *  velocity together (6-D), not of the positions alone (RTKLIB's). */
  bool fbkfCombineVelocity = true;
};

}  // namespace gss::rtk
