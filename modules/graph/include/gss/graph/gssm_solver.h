#pragma once
/** @file gssm_solver.h
 *  The global GSSM solution of a session: build the graph from the forward filter (GssmBuilder),
 *  float solve (LM, NESDIS), re-solve with variance factors from the post-fit residuals and a
 *  post-fit test, then integer ambiguity resolution inside the graph: LAMBDA on the arcs' joint
 *  covariance from the graph (relative to their component's pivot), partial AR by dropping the
 *  worst-determined arcs until ratio and bootstrapped success rate validate, fixing by elimination
 *  (held vertices) and re-solving while new arcs fix. Output sigmas from the selected inversion of
 *  the position blocks. */
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <functional>
#include <vector>

#include "gss/graph/gssm_builder.h"
#include "gss/graph/gssm_options.h"
#include "gss/graph/gssm_partial_ar.h"
#include "gss/graph/marginals.h"
#include "gss/rtk/fbkf_combiner.h"
#include "gss/rtk/filter_trajectory.h"
#include "gss/rtk/lambda.h"
#include "gss/rtk/measurement_store.h"

namespace gss::graph {

struct GssmReport {
  double build_s = 0, solve_s = 0, ar_s = 0, marginals_s = 0;
  /** Parts of build_s (gauge, graph, pattern of H) and of solve_s (symbolic analysis, assembly,
   *  numeric factorisation, triangular solves). */
  double gauge_s = 0, graph_s = 0, pattern_s = 0, analyze_s = 0, assemble_s = 0, factorize_s = 0, linearSolve_s = 0;
  int solves = 0, iterations = 0, arRounds = 0, lambdaCalls = 0;
  int assemblies = 0, factorizations = 0;  ///< of the solves (the marginals' own are in marginals_s / ar_s)
  int refreshes = 0;  ///< solves on the previous graph updated in place (reweighting) or with pinned arcs (AR)
  std::size_t unknowns = 0, positions = 0, arcs = 0, components = 0, arcsFixed = 0, edges = 0;
  std::size_t excludedPhase = 0, excludedCode = 0, excludedDoppler = 0, arcSplits = 0, arcPairs = 0;
  std::size_t readmitted = 0;  ///< SDs of the filter's gate rejections the graph took back (readmitSigmaFactor)
  std::size_t fixedEpochs = 0;
  std::size_t residualTestFloats = 0;  ///< epochs the fixed-DD residual test (FixedDdTest) left float
  std::size_t shortRunFloats = 0;  ///< epochs passing every rule left float as a run shorter than fixedMinRun
  double finalCost = 0;
  std::size_t segments = 1;  ///< graphs solved (SegmentedGssmSolver); counts and times are their sums
  std::size_t largestUnknowns = 0;  ///< of the largest graph (= unknowns for one graph)
  /** nnz(L) and flops of the largest factor analysed, and the fill-reducing ordering computed for
   *  the graph (CHOLMOD_AMD, ...; -1: none; segments: that of the largest factor). */
  double factorNonZeros = 0, factorFlops = 0;
  int factorOrdering = -1;

  /** Adds another graph's report (a segment of the same session). */
  void add(const GssmReport& o);
};

/** Whitened residual series, one per arc: series a is w[start[a] .. start[a + 1]), at positions
 *  position[...] in increasing order (w = residual / sigma). */
struct WhitenedSeries {
  std::vector<std::size_t> start{0};
  std::vector<uint32_t> position;
  std::vector<double> w;
};

/** Post-fit residual steps of a solved GSSM graph's arcs (arc splitting: GssmSolver over the
 *  session, SlidingWindowSolver over its window). Per arc, the SD phase residuals of the phase
 *  groups with >= 3 members (each group's common mode removed: e_i - sum e_j / s_j^2 / sum 1 / s_j^2,
 *  e_ref = 0), in group order; the step is the split point k maximising
 *  |mean_after - mean_before| / (s sqrt(1/k + 1/(n-k))), s^2 the arc's mean member variance (an NLOS
 *  onset or an undetected slip adds the same excess to every later epoch of the arc). The buffers
 *  are kept from call to call. */
class ArcResidualSteps {
 public:
  struct Residual {
    uint32_t position, member;  // member: index into GssmGraph::members (its arc and sigma)
    double e_m;                 // SD measured - model, common mode of the group removed
  };
  struct Step {
    std::size_t n = 0, k = 0;  ///< residuals of the arc, and before the step (0: none found)
    double step_m = 0, score = 0;
    uint32_t firstPositionAfter = 0, lastPositionBefore = 0, lastPosition = 0;
    uint32_t memberAfter = 0;  ///< the first member after the step (its record and slot)
  };
  /** Collects the residuals of `g`, whose arc ids are < numArcs (a counting sort: the residuals
   *  of a day, ~2M, are written once into an array of exactly their size). */
  void collect(const GssmGraph& g, std::size_t numArcs);
  /** The best step of `arc`'s series (k = 0 when it has fewer than two positions). */
  Step best(const GssmGraph& g, uint32_t arc) const;
  /** Whether a step is a split: above splitSigmaFactor sigmas and splitMinStep_m. */
  static bool splits(const Step& s, const GssmOptions& o) { return splits(s, o, o.splitMinStep_m); }
  static bool splits(const Step& s, const GssmOptions& o, double minStep_m) {
    return s.k > 0 && s.score > o.splitSigmaFactor && std::fabs(s.step_m) > minStep_m;
  }
  std::size_t numArcs() const { return arcStart_.empty() ? 0 : arcStart_.size() - 1; }
  /** The collected residuals whitened by their members' sigmas, one series per arc. */
  WhitenedSeries whitened(const GssmGraph& g) const;

 private:
  std::vector<std::size_t> arcStart_, next_;
  std::vector<Residual> res_;
  Eigen::VectorXd r_;
  std::vector<double> v_;  // one group's residuals without their common mode
};

/** The sums a long-run variance factor pools, of one position or of several: s = sum w_i^2 +
 *  2 sum w_i w_j over the residuals i at the position(s) and their pairs j (later in i's series,
 *  less than the correlation time after i), the residuals and the pairs counted. */
struct CorrelationSums {
  double s = 0, residuals = 0, pairs = 0;
  CorrelationSums& operator+=(const CorrelationSums& o) {
    s += o.s;
    residuals += o.residuals;
    pairs += o.pairs;
    return *this;
  }
  friend CorrelationSums operator-(CorrelationSums a, const CorrelationSums& b) {
    a.s -= b.s;
    a.residuals -= b.residuals;
    a.pairs -= b.pairs;
    return a;
  }
  /** F = max(1, s / residuals); 1 without a pair or with fewer than 3 residuals. */
  double factor() const { return residuals < 3 || pairs == 0 ? 1.0 : std::max(1.0, s / residuals); }
};

/** Residuals "less than the correlation time apart" are less than it minus this [s] apart: the
 *  positions' times are solution times (tag - SPP receiver clock), which jitter by microseconds
 *  (severe seed 1 at 1 Hz: steps of 0.999994 s); 10 ms keeps a 1 Hz session's ~1 s pairs out at
 *  1 s and a 10 Hz session's 0.9 s ones in. */
constexpr double kCorrelationLagMargin_s = 0.01;

/** CorrelationSums per position p < time_s.size() of `series`: its residuals at p, each with the
 *  later residuals of its series less than correlationTime_s after it (by time_s of their
 *  positions, kCorrelationLagMargin_s). */
std::vector<CorrelationSums> correlationSums(const WhitenedSeries& series, const std::vector<double>& time_s,
                                             double correlationTime_s);

/** Long-run variance factor per position of time-correlated residuals (a Bartlett-free truncated
 *  sum of the autocovariance): F_p = (sum w_i^2 + 2 sum_{i<j} w_i w_j) / n over the residuals in
 *  [t_p - halfWindow_s, t_p + halfWindow_s], the pairs of one series less than correlationTime_s
 *  apart (by time_s of their positions), clamped to >= 1 (correlationSums pooled, factor()). For
 *  white residuals of the right sigma F ~ 1; for residuals equal over the interval F ~ the epochs
 *  in it. A position whose window holds no such pair (a session sampled at >= correlationTime_s)
 *  keeps 1; so do all when correlationTime_s <= 0. */
std::vector<double> correlatedVarianceFactors(const WhitenedSeries& series, const std::vector<double>& time_s,
                                              double correlationTime_s, double halfWindow_s);

/** One satellite and frequency slot of a solved position, as `--sat-status` reports it. Residuals:
 *  the SD at the solution, measured - modelled, less its group's weighted common mode (the receiver
 *  clock and the reference's error) [m]; `used` 1 a member of the position's DD group, -1 excluded
 *  (the graph's post-fit test, the filter's gate, an arc split off), 0 no DD (a lone satellite, or
 *  no phase / code); residual and sigma 0 unless used. */
struct GssmSdStatus {
  uint32_t storeSat = 0;
  uint8_t slot = 0;
  bool hasRef = false;
  uint32_t refStoreSat = 0;  ///< the group's reference (its phase group's, else its code group's)
  float phaseResidual_m = 0, phaseSigma_m = 0, codeResidual_m = 0, codeSigma_m = 0;
  int8_t phaseUsed = 0, codeUsed = 0;
  uint32_t arc = 0;  ///< the graph's arc of the phase (after splits: the store's arc id)
};

/** A solved position with its SDs (GssmSolver::setStatusSink, SlidingWindowSolver::setStatusSink). */
struct GssmEpochStatus {
  rtk::CombinedEpoch epoch;
  std::size_t storeEpoch = 0;     ///< the session store's epoch
  /** The store the sds' storeSat / refStoreSat index: the session's (gss), or a window's local copy
   *  of its epochs' records (gss-window; valid during the sink's call only). */
  const rtk::MeasurementStore* store = nullptr;
  std::vector<GssmSdStatus> sds;  ///< the store epoch's satellites in store order, slot by slot
};
using GssmStatusSink = std::function<void(const GssmEpochStatus&)>;

/** The status of the solved positions of a graph, one position at a time (the global and the
 *  sliding-window solvers share it); keeps its scratch between calls. */
class GssmStatusFiller {
 public:
  /** es.sds and es.store for position p of graph g built over st from store: an entry per satellite
   *  record and slot of p's epoch (the exclusion bits of st, its arc), the members of p's phase and
   *  code groups with their residuals less the group's weighted common mode. `group`: on entry the
   *  index in g.groups of p's first group (groups are in position order), on return past its last. */
  void fill(const GssmGraph& g, const GssmState& st, const rtk::MeasurementStore& store, std::size_t p,
            std::size_t& group, GssmEpochStatus& es);

 private:
  Eigen::VectorXd r_;
  std::vector<double> v_;
};

class GssmSolver {
 public:
  GssmSolver(const rtk::RtkOptions& rtkOptions, const GssmOptions& options, const rtk::MeasurementStore& store);

  /** Called by solve() once per position in time order with its solution and SDs (`--sat-status`);
   *  none by default (nothing is computed for it then). */
  void setStatusSink(GssmStatusSink sink) { statusSink_ = std::move(sink); }

  /** `forward`: the forward filter pass run with details (bias records). One epoch per position. */
  std::vector<rtk::CombinedEpoch> solve(const rtk::FilterTrajectory& forward, const std::vector<rtk::ArcInfo>& arcs);

  const GssmReport& report() const { return report_; }
  /** The state after solve() (for tests: values, roles, anchors). */
  const GssmState& state() const { return state_; }

 private:
  class Solution;
  /** Builds the graph of the current state, optimises it and reads the values back. */
  void solveState(Solution& s);
  /** The same on the solved graph updated in place (GssmBuilder::refresh) after a reweighting pass;
   *  false (nothing solved) when the gauge or the structure changed: then solveState. */
  bool refreshState(Solution& s);
  /** The same after an AR round: the newly held arcs' vertices are pinned in the solved graph;
   *  false (nothing solved) when the graph cannot follow: then solveState. */
  bool pinHeldArcs(Solution& s);
  /** The in-place update both share: builder refresh through Optimizer::replaceEdge, then the
   *  solve; false (graph to rebuild) when the structure changed. t0: start of the update. */
  bool refreshAndOptimize(Solution& s, std::chrono::steady_clock::time_point t0);
  /** Optimises the built graph and reads the values back. */
  void optimizeSolution(Solution& s);
  /** Variance factors from the post-fit residuals (pooled over a window) and the post-fit test;
   *  false when the pass converged (no exclusion, no factor moved by more than reweightTolerance). */
  bool reweight(const Solution& s);
  /** Splits arcs at steps of their post-fit residual series; returns the number of splits. */
  std::size_t splitArcs(const Solution& s);
  /** One AR round on the solved graph; returns the number of arcs fixed. */
  std::size_t resolveAmbiguities(Solution& s);
  /** GssmOptions::arSmallWindow_s in positions at the session's median interval; 0 when off or
   *  not shorter than arWindow_epochs (10 s at 10 Hz is longer than the 30-position windows). */
  int smallArWindow_positions() const;
  /** Decorrelated partial AR of one set (joint covariance Q, relative to the anchors): fixes the
   *  arcs the validated combinations determine; returns how many. */
  std::size_t fixDecorrelated(const std::vector<uint32_t>& set, const Eigen::MatrixXd& Q);
  /** The forward filter's fixed DD integers as hypotheses: a pair of arcs whose graph difference
   *  is within GssmOptions::filterFixMaxOffset_cyc of the filter's integer with a scaled sigma
   *  below filterFixMaxSigma_cyc joins one integer cluster. Returns the number joined. */
  std::size_t adoptFilterFixes(Solution& s);
  /** The graph's arcs (a: f.sat, b: f.ref) at a filter fix of store epoch `storeEpoch`; false when
   *  the system takes no part in AR, either arc has no vertex, or they have different anchors. */
  bool graphArcsOfFilterFix(const GssmGraph& g, uint32_t storeEpoch, const rtk::FixedAmbiguity& f, uint32_t& a,
                            uint32_t& b) const;
  /** One forward-filter epoch's fixed DD integers, mapped to the graph's arcs once per AR round for
   *  both hypothesis tests. */
  struct FilterFixSet {
    struct Pair {
      uint32_t a, b;  // the graph's arcs of the satellite and of its reference
      int32_t value;  // N_a - N_b
    };
    std::vector<Pair> pairs;  ///< the pairs graphArcsOfFilterFix could map
    int satellites = 0;       ///< distinct AR-eligible satellites besides the references
    float ratio = 0;          ///< the filter's ratio at that epoch
    bool sameArcsAs(const FilterFixSet& o) const {
      return pairs.size() == o.pairs.size() &&
             std::equal(pairs.begin(), pairs.end(), o.pairs.begin(), [](const Pair& x, const Pair& y) { return x.a == y.a && x.b == y.b; });
    }
  };
  std::vector<FilterFixSet> filterFixSets(const GssmGraph& g) const;
  /** The filter's fixed sets of an epoch with >= GssmOptions::filterFixSetMinSatellites satellites,
   *  tested as a whole (chi-square on the graph's joint covariance); returns the pairs joined. */
  std::size_t adoptFilterFixSets(const GssmGraph& g, const Marginals& marginals, const std::vector<FilterFixSet>& sets);
  /** Holds `arc` at anchor + integer_cyc (and joins it to its anchor's cluster). */
  void fixArc(uint32_t arc, double integer_cyc, double ratio);
  /** Free arcs whose cluster reached their anchor's become Fixed at anchor + their offset. */
  std::size_t holdAnchoredClusters();
  std::vector<rtk::CombinedEpoch> output(Solution& s);
  /** The status of every position for statusSink_ (output()'s last step). */
  void reportStatus(const GssmGraph& g, const std::vector<rtk::CombinedEpoch>& out) const;
  /** Per unknown of a solved graph: its position component or arc, as a key that survives rebuilds. */
  std::vector<uint32_t> unknownKeys(const GssmGraph& g) const;
  /** Keeps the elimination order of a solved graph by key, and maps it to a new graph's unknowns. */
  void rememberOrdering(const GssmGraph& g, const std::vector<int>& permutation);
  std::vector<int> mappedOrdering(const GssmGraph& g) const;

  rtk::RtkOptions rtkOptions_;
  GssmOptions options_;
  const rtk::MeasurementStore& store_;
  GssmBuilder builder_;
  GssmState state_;
  GssmReport report_;
  GssmStatusSink statusSink_;
  rtk::LambdaSolver lambda_;
  PartialAmbiguityResolver partialResolver_;
  std::vector<int> previousRank_;  ///< by unknown key: position in the last solve's elimination order (-1: none)
  /** Per arc id: in a combination constraint added in the current AR round. */
  std::vector<char> comboTouched_;
  const rtk::FilterTrajectory* forward_ = nullptr;  ///< during solve()
};

}  // namespace gss::graph
