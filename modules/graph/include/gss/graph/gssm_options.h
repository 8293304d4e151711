#pragma once
/** @file gssm_options.h
 *  Options of the global graphical-state-space solution (`--mode gss`), read from the [gss] section
 *  of the configuration (every key documented in config/default.ini). One plain struct handed to
 *  the builder and solver by their owner. The measurement model (elevation weighting, systems,
 *  frequencies, AR elevation mask) is the filter's RtkOptions, so filter and graph agree. */
#include <cstddef>
#include <cstdint>

#include "gss/graph/sparse_cholesky.h"

namespace gss::graph {

/** Systems that inter-system difference edges join: none, GPS with QZSS (one signal design,
 *  one time scale), or every system the graph uses (ordered: each set holds the one before). */
enum class InterSystemPairs : uint8_t { Off, GpsQzss, All };

struct GssmOptions {
  // ---- measurements
  /** Code sigma / phase sigma of the DD code groups. As the filter's converged eratio: the graph
   *  averages code over whole arcs, and canyon code errors are correlated over tens of seconds
   *  (300 gave 3.0 m 3-D RMS on the simulated canyon, 3000 0.5 m). */
  double codePhaseRatio = 3000.0;
  /** The same for an epoch without rover Doppler: no Doppler displacement edge carries the
   *  trajectory there, so code must (the Fujisawa drive degraded by the canyon preset, no Doppler
   *  in its files: 3-D RMS 4.9 / 1.1 m at 300 vs 8.5 / 2.5 m at 3000, seeds 1 / 2). */
  double codePhaseRatioWithoutDoppler = 300.0;
  /** The ratio of an epoch with at least codeRedundantMinSatellites satellites with code (above the
   *  mask, any system), Doppler or not: there an NLOS or multipath pseudorange stands out in the
   *  residuals and is de-weighted by the reweighting and the post-fit test, so code keeps the
   *  filter's weight and lets the graph fix open stretches between canyons (the filter fixes them
   *  from their second epoch; at 3000 their arcs kept 2-5 cycle sigmas). 0 satellites: off. */
  double codePhaseRatioRedundant = 100.0;
  int codeRedundantMinSatellites = 10;
  /** Huber threshold of a code group on its whitened norm: sqrt(m) + k for m DDs (<= 0: no kernel). */
  double codeHuberK = 2.0;
  /** Huber threshold of a phase group, as for code (<= 0: no kernel; phase outliers are removed by
   *  the post-fit test instead). */
  double phaseHuberK = 2.0;

  /** The graph's weight of the relative C/N0 model (rtk::RtkOptions::cn0DeficitWeight, which is
   *  the filter's; the deficits and the free band are the store's and rtk's): variances x 10^(w
   *  max(0, d - free) / 10). doc/filter.md "Relative C/N0": 1 in the graph, 0 in the filter. */
  double cn0DeficitWeight = 1.0;

  /** SDs whose DD the forward filter's innovation gate rejected (against its prediction: NLOS
   *  phase, code outliers) start excluded from the graph. */
  bool useFilterRejections = true;
  /** The forward pass under the graph runs the filter's innovation test (rtk.innovation_test_alpha).
   *  Off: the graph tests the rows itself and measured no gain from it (config/default.ini). */
  bool filterInnovationTest = false;
  /** After the first float solve, those rejections are tested against the graph's solution
   *  (GssmBuilder::readmitFilterRejections): an SD within this many sigmas of it joins again and
   *  the graph is solved once more. <= 0: the rejections stay. */
  double readmitSigmaFactor = 4.0;
  /** `--mode gss`: an epoch without Doppler whose rejected phase DDs exceed this fraction of the
   *  phase DDs the filter formed keeps none of its rejections: without Doppler the filter's
   *  velocity comes from position changes, and its drifted prediction then rejects the good phase
   *  of continuing arcs. With Doppler mass rejections are NLOS onsets and are kept. 0 = no limit.
   *  gss-window keeps every rejection (config/default.ini). */
  double filterRejectionMaxFraction = 0.5;

  // ---- motion and priors
  /** White-jerk sqrt-PSDs in local ENU [m/s^3 / sqrt(Hz)], horizontal and vertical (lesson 2: a real
   *  car 0.3-1 / 0.03-0.1); <= 0 disables the motion edges. */
  double jerkSqrtPsdH = 0.1, jerkSqrtPsdV = 0.01;
  /** Doppler displacement edges between consecutive positions at most this far apart [s] (the
   *  chord approximates the mean velocity); <= 0: none. */
  double maxDopplerInterval_s = 2.0;
  /** Zenith sigma of the rover Doppler as a range rate [m/s] (sigma^2 = s^2 (1 + 1/sin^2 el) / 2 as
   *  the filter's); 0: the filter's doppler_sigma. */
  double dopplerSigma_mps = 0.02;
  /** Doppler edges: subtract the trapezoid rule's error dt^2/12 rdot'' from the mean of the end
   *  range rates (rdot'' from the neighbouring epochs' Dopplers). */
  bool dopplerCurvature = true;
  /** Huber threshold of a Doppler group, as for code (<= 0: no kernel). */
  double dopplerHuberK = 2.0;
  /** Inter-system differences (InterSystemDifferenceEdge): per epoch and slot the contrast of the
   *  systems' weighted-mean SDs, with a float bias per system pair (phase: per pair of gauge
   *  components), so a system with one satellite still measures. Which systems take part, for
   *  phase and for code (config/default.ini has the measurements). gss only (gss-window: off). */
  InterSystemPairs interSystemPhase = InterSystemPairs::GpsQzss;
  InterSystemPairs interSystemCode = InterSystemPairs::GpsQzss;
  /** ... and at an epoch and slot whose DD groups (of that type) have no DD at all, these systems
   *  (phase and code): there the inter-system difference is all the epoch measures. */
  InterSystemPairs interSystemWithoutDds = InterSystemPairs::All;
  /** A gap longer than this between consecutive solutions breaks the motion chain [s]. The
   *  white-jerk covariance grows with the gap (WhiteJerkEdge), so bridging an outage only adds
   *  what the motion model knows: a cut chain leaves the positions after the outage tied to
   *  nothing but the prior at the filter's drifted prediction. */
  double maxMotionGap_s = 30.0;
  /** Sigma of a per-epoch prior on the filter's position [m] (a regulariser for epochs with too few
   *  DDs; the filter's fixes are hypotheses, not constraints: lesson 6); <= 0: none. */
  double positionPriorSigma_m = 30.0;
  /** A run of positions without a DD spanning at least movingGapMin_s (from the last position
   *  before it to the first after) whose forward prediction moves faster than stationarySpeed_mps
   *  gets movingGapPriorSigma_m instead of positionPriorSigma_m: the forward filter's constant-
   *  velocity extrapolation of a moving vehicle over tens of seconds is not information (a car
   *  turns and stops; the priors of every epoch, as if independent, held the bridge at a
   *  prediction 100-200 m off), so the motion chain bridges the gap between its two ends. A
   *  stationary prediction keeps its priors: a stopped car mostly stays stopped, and the chain's
   *  smooth bridge would creep towards the velocity after the gap. <= 0: off. */
  double movingGapMin_s = 20.0;
  double stationarySpeed_mps = 0.5;
  double movingGapPriorSigma_m = 300.0;
  /** Every run of positions without a DD gets NoReverseEdges of this sigma [m] on its consecutive
   *  displacements (from the position before it to the one after), against the horizontal direction
   *  from noReverseReach positions before the run to as many after it, in the linearisation at
   *  build (when that is > 1 m): a smooth bridge between a stop and a start reverses (severe s8:
   *  137 m), or overshoots and comes back. <= 0: none. */
  double noReverseSigma_m = 0.1;
  int noReverseReach = 3;
  /** For those edges a position without phase DDs counts as measured only with at least this many
   *  code DDs (per system the most of any frequency): fewer cannot hold a 3-D position, and a
   *  one- or two-DD stretch inside a canyon gap cut the run in two (canyon s3: 16 m off). */
  int noReverseMinCodeDds = 3;

  // ---- solve, reweighting, robustness
  int maxIterations = 30;
  Ordering ordering = Ordering::Nesdis;
  /** Re-solves with variance factors from the post-fit residuals (0 = none). */
  int reweightPasses = 2;
  /** A reweighting pass that excludes nothing and moves no variance factor by more than this
   *  fraction has converged: the passes end there, without its re-solve (clean 1 Hz data: the
   *  factors stay at 1, and both re-solves moved positions by < 2e-6 m). */
  double reweightTolerance = 0.01;
  /** Half-width [epochs] of the window over which the variance factor of an epoch is pooled. */
  int reweightHalfWindow_epochs = 5;
  /** Bounds of the variance factors: phase factors stay >= 1 (the elevation model is the open-sky
   *  floor); code factors may fall to minCodeVarianceFactor (the a-priori code ratio is deliberately
   *  weak, the residuals tell how good the code really is). */
  double maxVarianceFactor = 1000.0;
  double minCodeVarianceFactor = 1.0;
  /** Post-fit test: an SD (phase or code) whose common-mode-free residual exceeds this many sigmas
   *  (its scaled sigma) is removed for that epoch before the next solve (the worst per group and
   *  pass); 0 = off. */
  double postfitSigmaFactor = 5.0;
  /** Motion edges take part in the reweighting, horizontal and vertical apart: the white-jerk PSD
   *  of a stretch is scaled by the pooled whitened jerk residuals (a car drives straight, then
   *  brakes and turns: its jerk is not one constant), within [1, maxMotionVarianceFactor], so the
   *  model only loosens from jerkSqrtPsdH/V. */
  bool reweightMotion = true;
  double maxMotionVarianceFactor = 100.0;
  /** Doppler groups take part in the reweighting / the post-fit test. */
  bool reweightDoppler = false, postfitDoppler = false;

  /** Arc splitting: a step in an arc's post-fit SD phase residuals (common mode removed) larger
   *  than splitMinStep_m and splitSigmaFactor sigmas of the step estimate splits the arc there (a
   *  slip the detectors missed, or an NLOS onset, whose excess path is the same on code and phase
   *  and so invisible to geometry-free and Melbourne-Wubbena tests); one split per arc per pass. */
  int maxSplitPasses = 4;
  double splitMinStep_m = 0.3;
  double splitSigmaFactor = 6.0;
  /** gss-window: the smallest step that splits an arc the window has fixed (not a pivot: its value
   *  is a gauge, not a validated integer). The integer and the other fixed arcs keep the positions,
   *  so a 1-cycle slip on L1 and L2 without LLI (0.19 / 0.24 m on the SDs) stands out; the batch
   *  modes' windowed geometry-free test finds it, but the stream cannot look ahead for that
   *  (static-24h: 4679 float epochs to the arc's lock loss at splitMinStep_m). */
  double windowFixedSplitMinStep_m = 0.1;
  /** gss-window: a step splits an arc only with at least this many of the arc's epochs after it
   *  (the newest epoch ends every series and its position is held by the motion model alone). */
  int windowSplitMinEpochsAfter = 2;

  // ---- ambiguity resolution in the graph
  bool ambiguityResolution = true;
  double ratioThreshold = 3.0;
  double minSuccessRate = 0.999;
  /** Candidates need a float marginal sigma below this [cycles]. */
  double maxCandidateSigma_cyc = 10.0;
  /** LAMBDA sets: Epochs = per epoch, the candidate arcs it observes (as the filter, with the batch
   *  covariance); Chunks = time-ordered chunks of candidates; Windows = the candidates whose arcs
   *  overlap a window of arWindow_epochs positions (windows advance by half their length): the
   *  batch correlates arcs across time, so a canyon epoch's 5-7 satellites need not validate alone. */
  enum class ArSets : uint8_t { Epochs, Chunks, Windows };
  ArSets arSets = ArSets::Windows;
  int arWindow_epochs = 30;
  /** Windows: then sets of arSmallWindow_s seconds (0: none; in positions at the median interval,
   *  only when fewer than arWindow_epochs) for the arcs still free. A long window joins a short
   *  open stretch's arcs to a canyon's biased floats, which keep the set from validating; the
   *  stretch is a time of the drive, the long window's length a set size. Its wrong fixes (an
   *  isolated island of the real degraded Fujisawa drive before rtk.gate_code_sigmas, an edge epoch
   *  of canyon seed 3 at a 2.45 cm sigma) went with maxFixedPositionSigma_m 0.02 (config/default.ini
   *  ar_small_window). */
  double arSmallWindow_s = 10.0;
  /** Partial AR: Decorrelated = fix the largest trailing subset of the LAMBDA-decorrelated
   *  combinations that validates (gssm_partial_ar.h) and resolve the arcs it determines; DropArcs =
   *  drop whole arcs (dropByVariance) until the set validates. */
  enum class ArPartial : uint8_t { Decorrelated, DropArcs };
  ArPartial arPartial = ArPartial::Decorrelated;
  /** Decorrelated: an arc is resolved when its sigma conditioned on the fixed combinations is below this [cycles]. */
  double maxConditionalSigma_cyc = 0.05;
  /** Decorrelated: the batch covariance is multiplied by this for the success rate and the
   *  conditional sigmas (the ratio is scale-free): canyon errors are correlated over the arcs,
   *  which the batch takes as white, so its covariance is optimistic. */
  double arCovarianceScale = 4.0;
  /** Candidates per LAMBDA set (the best-determined ones; chunks keep 24 h files affordable). */
  int maxAmbiguitySet = 40;
  /** Partial AR drops the largest-variance arc first (else the largest contributor to the best
   *  candidate's squared norm). */
  bool dropByVariance = true;
  /** Fewest ambiguities a validated (partial) set may have. */
  int minAmbiguities = 4;
  /** Decorrelated partial AR: a fixed combination that is the difference of two unresolved arcs
   *  (N_i - N_j = k, one anchor) joins their integer clusters; the cluster is tied in the graph by
   *  AmbiguityCombinationEdges of this sigma [cycles] (a window whose DDs all validate while its
   *  arcs are linked to the pivot only through a long chain of short arcs still fixes its DDs). */
  bool arPairConstraints = true;
  /** The same for the other validated combinations (more arcs, or arcs of different anchors). */
  bool arCombinationConstraints = false;
  double integerConstraintSigma_cyc = 1e-4;
  /** The forward filter's fixed DD integers are hypotheses the graph tests (lesson 6: not
   *  constraints): accepted when the graph's float difference of the two arcs is within
   *  filterFixMaxOffset_cyc of it and its sigma (scaled by arCovarianceScale) below
   *  filterFixMaxSigma_cyc. */
  bool testFilterFixes = true;
  double filterFixMaxOffset_cyc = 0.25;
  double filterFixMaxSigma_cyc = 0.15;
  /** A filter epoch's whole fixed set (>= this many satellites besides the references; 0 = off)
   *  is also tested jointly: d^T (s C Q C^T)^-1 d <= chi2_m(filterFixSetProbability), d the graph's
   *  float DD differences minus the filter's integers, s = arCovarianceScale. */
  int filterFixSetMinSatellites = 8;
  double filterFixSetProbability = 0.999;
  /** AR -> fix -> re-solve rounds (stop earlier when nothing new fixes). */
  int maxArRounds = 4;
  /** Q=1: an epoch needs phase DDs between fixed arcs (the pivot counts as fixed) to this many
   *  satellites (an L1 and an L2 DD of one satellite are one direction: 4 DDs of 2 satellites left
   *  13 cm errors labelled fixed) ... */
  int minFixedDds = 5;
  /** ... and at least this fraction of its phase DDs between fixed arcs ... */
  double minFixedDdFraction = 0.7;
  /** ... and a 3-D marginal position sigma below this [m] (config/default.ini: 0.03 left 29 wrong
   *  fixes on kinematic-10hz-1h, 0.025 none; 0.02: every wrong fix left at 1 Hz was an edge epoch
   *  at 2.0-2.5 cm with a 4-5.5 sigma error). */
  double maxFixedPositionSigma_m = 0.02;
  /** ... and its fixed phase DDs' post-fit residuals pass a chi-square test at this probability,
   *  scaled by the session's level (FixedDdTest, gssm_fixed_test.h); 0 = no test. */
  double fixedResidualTestP = 0.999;
  /** ... and it is one of at least this many consecutive positions that pass every rule above
   *  (--mode gss; 1 = no such rule): a lone fixed epoch between float ones sits on the trajectory its
   *  failing neighbours bend (config/default.ini). */
  int fixedMinRun = 2;
  /** Output covariances (and so the Q=1 sigma test above) are scaled per position by the long-run
   *  variance factor of the post-fit phase residuals, F = (sum w_i^2 + 2 sum w_i w_j) / n over the
   *  residual pairs of one arc less than correlationTime_s apart (w = SD residual / its sigma, common
   *  mode removed), pooled over +- correlationHalfWindow_s, F >= 1 (correlatedVarianceFactors). The
   *  graph weights every epoch as independent; at 10 Hz the canyon multipath (Gauss-Markov, tau 8 s)
   *  makes consecutive residuals correlated (kinematic-10hz-1h: lag 0.1 s 0.47, 1 s 0.36, 5 s 0.17)
   *  and the white-jerk chain averages tens of them as if independent: 7 mm sigmas on 11 cm errors.
   *  Below correlationTime_s every pair counts, so a session sampled at >= correlationTime_s (1 Hz
   *  at 1 s) is unchanged (no pair): the information per second no longer grows with the rate
   *  beyond the 1 Hz sessions the rules were chosen on. Positions are not changed. gss-window does
   *  it causally (SlidingWindowSolver: the pairs with the window's later epochs). 0: off. */
  double correlationTime_s = 1.0;
  double correlationHalfWindow_s = 5.0;

  // ---- segments of a long session (`--mode gss`, gssm_segments.h)
  /** A session of more positions than this is solved as overlapping segments of about this many
   *  (each its own global graph, SegmentedGssmSolver), so the graph's memory is bounded by the
   *  segment, not the file; 0: one graph however long. */
  std::size_t segmentEpochs = 7200;
  /** Positions each segment extends beyond its output range on either side: an output epoch near a
   *  cut still has this much data before and after it in its graph. */
  std::size_t segmentOverlapEpochs = 600;
  /** Worker threads solving segments while the forward pass goes on (each holds one segment's
   *  graph; the output is the same for any number: a segment is handed over when the pass reaches
   *  its end). 1: the pass and one graph at a time, the two cores of the reference machine. */
  int segmentThreads = 1;

  // ---- sliding window (`--mode gss-window`, gssm_window.h)
  /** Positions in the fixed-lag window (>= 3): an epoch is output with this many - 1 epochs of
   *  future information; older ones are marginalised into a prior (the reference implementation's 10). */
  int windowEpochs = 10;
  /** The window's white-jerk sqrt-PSDs (fixed: no motion reweighting in the window, which pools
   *  too few residuals to loosen a stiff start at a turn). With the global graph's adaptive 0.1 /
   *  0.01 the canyon seed 1 window 10 had 1 wrong fix and 1.38 vs 1.10 m 3-D RMS; the degraded
   *  Spirent run was better with it (0.59 vs 1.09 m, 2 vs 3 wrong). */
  double windowJerkSqrtPsdH = 0.5, windowJerkSqrtPsdV = 0.05;
  /** The window's maxFixedPositionSigma_m: it labels an epoch with windowEpochs - 1 epochs of
   *  future data where gss has the whole file to contradict a set fixed on biased floats, and at
   *  0.02 its wrong fixes were epochs at 1.84-1.98 cm (canyon seed 8 at 1 Hz, kinematic-10hz-1h:
   *  6-12 cm off); config/default.ini window_max_fixed_sigma. */
  double windowMaxFixedPositionSigma_m = 0.0175;
};

}  // namespace gss::graph
