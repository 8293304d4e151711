#pragma once
/** @file gssm_window.h
 *  The fixed-lag sliding-window GSSM (`--mode gss-window`): the graph of the global model
 *  (GssmBuilder's DD phase/code groups, Doppler and white-jerk edges, weak position prior) over the
 *  last N positions only, with everything older folded into one dense MarginalPriorEdge.
 *
 *  Each slide: the newest epoch enters; the window graph (N positions, the arcs seen in it or in the
 *  prior) is built and solved (LM), integer AR runs on the window's marginal covariance of its free
 *  arcs (PartialAmbiguityResolver; validated arcs are held; fewer than minAmbiguities free arcs may
 *  join as many validated ones); the oldest position is output with its marginal covariance (N - 1
 *  epochs of future information, the whole past through the prior), scaled for time-correlated
 *  phase errors (OutputCorrelation), and the Q=1 rule of the global graph; the window's variance
 *  factors and post-fit exclusions are updated from the residuals for the next slide (a running
 *  IRLS); then the oldest position is marginalised together with the arcs
 *  whose last epoch it was (once known to have ended: ArcInfo::open): every edge touching them and the previous prior are linearised at the
 *  solution and Schur-complemented onto the vertices that stay (marginal_prior_edge.h). The
 *  session's first codeRatioInitEpochs epochs weight code with the filter's initial ratio.
 *
 *  Gauge: SD ambiguities of one (system, slot) are seen only as differences. Arcs linked by DD
 *  groups share a "lattice": one held arc (the pivot, or fixed arcs held at origin + integer) and
 *  the origin value the integers refer to. When a lattice loses its last held arc, its prior
 *  information on the common shift of its arcs is removed (removeCommonShift: the prior was
 *  relative to the old pivot) and the arc that lives longest (livesLonger: in a stream an open arc,
 *  the one tracked longest so far) becomes the new pivot at its current value. When a window component links two lattices, the one with fewer held arcs is re-gauged the
 *  same way and its held arcs are released.
 *
 *  Memory: the window's state is O(N + active arcs): N epochs copied into a small MeasurementStore
 *  the builder reads, the active arcs, the lattices and a prior of 3 x (motion order) + active arcs
 *  unknowns; besides, one start value per arc id (12 bytes). The inputs (the store, the forward
 *  pass and the arc table) are the caller's: `gssrtk solve --mode gss-window` streams them
 *  (WindowStream, gssm_window_stream.h: a rolling store of the window's span, the filter's output
 *  of one epoch, 20 bytes of arc table per arc id), so the process memory is flat in the file's
 *  length (doc/design.md "gss-window"); solve() takes a whole session.
 *
 *  Arc splitting, causal: after each solve the window's arcs' post-fit SD phase residuals are
 *  scanned for a step (ArcResidualSteps, the global graph's statistic and thresholds) with at
 *  least 2 epochs after it, after the early reweighting position; the arc with the largest one
 *  ends at the epoch before it, a new arc (a window arc id, ArcSegment) takes the satellite-slot's
 *  later records, held and fixed arcs included (a slip after the fix), and the window is re-solved
 *  (up to maxSplitPasses splits per slide). Every epoch it changes is still in the window.
 *  GLONASS: in the graph as the global one's (graphUsesSystem), in AR and Q=1 only when
 *  arEligibleSystem. Not in the window: the Doppler curvature of the window's first pair. */
#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/time.h"
#include "gss/graph/gssm_builder.h"
#include "gss/graph/gssm_fixed_test.h"
#include "gss/graph/gssm_options.h"
#include "gss/graph/gssm_partial_ar.h"
#include "gss/graph/gssm_solver.h"
#include "gss/graph/marginal_prior_edge.h"
#include "gss/rtk/fbkf_combiner.h"
#include "gss/rtk/filter_trajectory.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/slip_detector.h"

namespace gss::graph {

struct WindowReport {
  std::size_t epochsIn = 0, epochsOut = 0, fixedEpochs = 0, nonFinite = 0;
  std::size_t residualTestFloats = 0;  ///< epochs the fixed-DD residual test (FixedDdTest) left float
  std::size_t solves = 0, iterations = 0, lambdaCalls = 0, arcsFixed = 0;
  std::size_t marginalisations = 0, handovers = 0, latticeMerges = 0, excludedPhase = 0, excludedCode = 0, arcSplits = 0;
  std::size_t maxUnknowns = 0, maxPriorDimension = 0, maxActiveArcs = 0;
  double build_s = 0, solve_s = 0, ar_s = 0, output_s = 0, marginalise_s = 0;
};

/** Time-correlated phase errors in the window's output sigmas (GssmOptions::correlationTime_s),
 *  with what the window knows when an epoch leaves it: the epoch's CorrelationSums in its last
 *  solve (its post-fit phase residuals and their pairs with the window's later epochs: N - 1 epochs
 *  of future, every pair below the correlation time once they span it), pooled with the sums the
 *  epochs output in the halfWindow_s before it had when they left. The global graph pools +- the
 *  half window over the session's final residuals (correlatedVarianceFactors). */
class OutputCorrelation {
 public:
  explicit OutputCorrelation(double halfWindow_s) : halfWindow_s_(halfWindow_s) {}
  /** The long-run variance factor (>= 1) of the epoch leaving at `time` with `own`; keeps `own`. */
  double leave(gnss::GpsTime time, const CorrelationSums& own);

 private:
  struct Left {
    gnss::GpsTime time;
    CorrelationSums sums;
  };
  double halfWindow_s_;
  std::deque<Left> left_;  ///< the epochs output in the last halfWindow_s, oldest first
};

class SlidingWindowSolver {
 public:
  using Sink = std::function<void(const rtk::CombinedEpoch&)>;

  /** `windowEpochs` >= 3 (std::invalid_argument otherwise). `startValues`: per arc id a start
   *  value of its SD ambiguity (none: from the epoch's code), e.g. the forward pass's most converged
   *  bias records; a stream offers more through startValues() before the arc enters. `store` and
   *  `arcs` may grow while the window runs (a rolling store keeps every epoch from
   *  oldestStoreEpoch() on; an open arc stays in the window until it has ended). Every epoch
   *  leaving the window goes to `sink`, in time order. */
  SlidingWindowSolver(const rtk::RtkOptions& rtkOptions, const GssmOptions& options, const rtk::MeasurementStore& store,
                      const std::vector<rtk::ArcInfo>& arcs, int windowEpochs, rtk::ArcStartValues startValues,
                      Sink sink);
  ~SlidingWindowSolver();

  /** Epoch `index` of the forward pass (skipped without a solution): its position is the start
   *  value, the SDs of the DDs its innovation gate rejected start excluded. */
  void addEpoch(const rtk::FilterTrajectory& forward, std::size_t index);
  /** Outputs the epochs still in the window. */
  void finish();

  /** The whole session: every epoch of `forward` (run with details) through the window. */
  static std::vector<rtk::CombinedEpoch> solve(const rtk::RtkOptions& rtkOptions, const GssmOptions& options,
                                               const rtk::MeasurementStore& store, const rtk::FilterTrajectory& forward,
                                               const std::vector<rtk::ArcInfo>& arcs, int windowEpochs,
                                               WindowReport* report = nullptr);

  /** Called once per output epoch, right after the solution sink, with the window graph's status
   *  of that position (`--sat-status`; GssmStatusFiller): storeSat indices into the window's local
   *  copy of its records (GssmEpochStatus::store, valid during the call), arc = the session arc
   *  (the slip detector's, also where the window split it). None by default. */
  void setStatusSink(GssmStatusSink sink) { statusSink_ = std::move(sink); }
  const WindowReport& report() const { return report_; }
  std::size_t windowSize() const { return count_; }
  /** The oldest store epoch the window still reads (SIZE_MAX when empty). */
  std::size_t oldestStoreEpoch() const;
  rtk::ArcStartValues& startValues() { return startValues_; }

 private:
  /** One position of the window. */
  struct WindowEpoch {
    uint64_t sequence = 0;  ///< running number (the prior's key of its position)
    uint32_t storeEpoch = 0;
    gnss::GpsTime time;
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero(), filterPosition_m = Eigen::Vector3d::Zero();
    std::vector<uint8_t> excluded;  ///< per satellite record of the epoch and slot (GssmState bits)
    float phaseFactor = 1, codeFactor = 1;  ///< variance factors from the window's residuals
    /** Code weighted as the filter's first epochs (rtk codePhaseRatio instead of the graph's): a
     *  window without past position information converges on code as a fresh filter does. */
    bool initialCode = false;
  };
  /** An arc seen in the window or carried by the prior. */
  struct ActiveArc {
    uint32_t id = 0;  ///< the session's arc id, or a window arc id (kSplitArcBit) after a split
    double value_cyc = 0;
    ArcRole role = ArcRole::Unused;
    uint32_t lattice = 0;  ///< 0: none yet
    float fixRatio = 0;
    bool inPrior = false, inGroups = false;
    bool arEligible = true;  ///< its system takes part in AR and Q=1 (arEligibleSystem)
  };
  /** A part of a session arc cut by a split: the session arc's records from store epoch
   *  firstEpoch on are arc `id`'s, up to its own split (lastEpoch: its last epoch before it). */
  struct ArcSegment {
    static constexpr uint32_t kOpen = UINT32_MAX;
    uint32_t id = 0, sessionArc = 0, firstEpoch = 0, lastEpoch = kOpen;
    uint32_t epochsBefore = 0;  ///< the session arc's epochs before firstEpoch (for livesLonger)
  };
  static constexpr uint32_t kSplitArcBit = 0x80000000u;
  struct Lattice {
    uint32_t id = 0;
    double origin_cyc = 0;  ///< integers are relative to this value
  };
  /** What identifies a prior unknown across graph rebuilds. */
  struct PriorKey {
    bool position = false;
    uint64_t key = 0;  ///< position: sequence; arc: arc id
  };
  class Window;  // the built graph and its optimiser

  WindowEpoch& at(std::size_t i) { return ring_[(head_ + i) % ring_.size()]; }
  /** The arc's last epoch is at or before store epoch `e` and it has ended (see ArcInfo::open). */
  bool endedBy(uint32_t arcId, uint32_t e) const;
  /** The session's ArcInfo of a window arc (cut by a split: ended at its segment's last epoch). */
  rtk::ArcInfo arcInfo(uint32_t arcId) const;
  /** The window arc of a store record's session arc at store epoch `e` (itself unless split). */
  uint32_t windowArcId(uint32_t sessionArc, uint32_t e) const;
  /** The new pivot of a lattice is the arc that lives longest (see the file comment). */
  bool livesLonger(const ActiveArc& a, const ActiveArc& b) const;
  ActiveArc* findArc(uint32_t id);
  Lattice* findLattice(uint32_t id);
  /** Copies the window's epochs into the local store and the GssmState the builder reads. The
   *  previous graph is freed first: its edges point into the local store's records. */
  void prepareState(Window& previous);
  /** Lattices of the window's components: a new one (with a pivot) for unlinked arcs, merges when
   *  a component links two, re-originating one whose held arcs have ended. */
  void updateGauge();
  /** Builds and solves the window graph; reads the values back. */
  void solveWindow(Window& w);
  /** Splits arcs at steps of their post-fit residuals (ArcResidualSteps); returns the splits. */
  std::size_t splitArcs(const Window& w);
  /** One AR attempt on the solved window; returns the arcs fixed. */
  std::size_t resolveAmbiguities(Window& w);
  /** Variance factors and the post-fit test from the solved window's residuals, for the next
   *  slide's build, on the epochs at the positions reweightedAt() (reweightPasses per epoch). */
  void reweight(const Window& w);
  bool reweightedAt(std::size_t position) const;
  /** The window position of an epoch's first reweighting pass, max(2, N / 4). */
  std::size_t earlyReweightPosition() const { return std::max<std::size_t>(2, ring_.size() / 4); }
  void emitOldest(Window& w);
  /** statusSink_'s call for the epoch emitOldest() output. */
  void emitOldestStatus(const GssmGraph& g, const rtk::CombinedEpoch& c);
  /** The oldest epoch's long-run variance factor from the solved window (OutputCorrelation). */
  double oldestCorrelationFactor(const GssmGraph& g);
  void marginaliseOldest(Window& w);
  /** Removes the common shift of `lattice`'s arcs from the prior. */
  void removeLatticeShift(uint32_t lattice);
  /** Solve, AR, output and marginalise the oldest epoch, slide. */
  void slide();

  rtk::RtkOptions rtkOptions_;
  GssmOptions options_;
  const rtk::MeasurementStore& store_;
  const std::vector<rtk::ArcInfo>& arcs_;
  rtk::ArcStartValues startValues_;
  Sink sink_;
  GssmStatusSink statusSink_;
  GssmStatusFiller statusFiller_;
  GssmEpochStatus status_;  ///< capacity reused
  // window
  std::vector<WindowEpoch> ring_;
  std::size_t head_ = 0, count_ = 0;
  uint64_t nextSequence_ = 0;
  std::vector<ActiveArc> active_;
  std::vector<Lattice> lattices_;
  uint32_t nextLattice_ = 1;
  std::vector<ArcSegment> segments_;  ///< of split arcs still in the window
  uint32_t nextSplitArc_ = kSplitArcBit + 1;
  ArcResidualSteps steps_;
  OutputCorrelation correlation_;
  std::vector<double> windowTimes_s_;  // correlation scratch: the window's epochs since the oldest
  // prior: keys, H, b, x0 (no vertices between rebuilds)
  std::vector<PriorKey> priorKeys_;
  Eigen::MatrixXd priorH_;
  Eigen::VectorXd priorB_, priorX0_;
  // the builder's view of the window
  rtk::MeasurementStore local_;
  GssmBuilder builder_;
  GssmState state_;
  PartialAmbiguityResolver resolver_;
  /** For fewer free arcs than minAmbiguities joining at least minAmbiguities fixed ones. */
  PartialAmbiguityResolver joinResolver_;
  FixedDdTest residualTest_;  ///< the Q=1 labels' last gate (GssmOptions::fixedResidualTestP)
  Eigen::VectorXd residualScratch_;
  std::vector<GssmMember> members_;
  std::vector<double> sumS_, sumM_;  // reweight scratch
  std::vector<double> postfitU_;     // the post-fit test's residuals of one group
  WindowReport report_;
};

}  // namespace gss::graph
