#include "gss/graph/gssm_solver.h"

#include <algorithm>
#include <stdexcept>
#include <chrono>
#include <climits>
#include <cmath>
#include <memory>
#include <numeric>

#include <Eigen/Cholesky>

#include "gss/gnss/chi_square.h"
#include "gss/gnss/median.h"
#include "gss/graph/gssm_fixed_test.h"
#include "gss/graph/optimizer.h"

namespace gss::graph {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
constexpr uint8_t kExcludedBit[3] = {kExcludedPhase, kExcludedCode, kExcludedDoppler};
bool held(ArcRole r) { return r == ArcRole::Pivot || r == ArcRole::Fixed; }
/** Unknowns of a numbered graph: the end of the last free vertex's block. */
int unknownCount(const GssmGraph& g) {
  int n = 0;
  for (const auto& v : g.graph.vertices())
    if (v->stateOffset() >= 0) n = std::max(n, v->stateOffset() + v->dimension());
  return n;
}
}  // namespace

void GssmReport::add(const GssmReport& o) {
  for (auto [a, b] : {std::pair{&build_s, o.build_s}, {&solve_s, o.solve_s}, {&ar_s, o.ar_s}, {&marginals_s, o.marginals_s},
                      {&gauge_s, o.gauge_s}, {&graph_s, o.graph_s}, {&pattern_s, o.pattern_s}, {&analyze_s, o.analyze_s},
                      {&assemble_s, o.assemble_s}, {&factorize_s, o.factorize_s}, {&linearSolve_s, o.linearSolve_s},
                      {&finalCost, o.finalCost}})
    *a += b;
  for (auto [a, b] : {std::pair{&solves, o.solves}, {&iterations, o.iterations}, {&arRounds, o.arRounds},
                      {&lambdaCalls, o.lambdaCalls}, {&assemblies, o.assemblies}, {&factorizations, o.factorizations},
                      {&refreshes, o.refreshes}})
    *a += b;
  for (auto [a, b] : {std::pair{&unknowns, o.unknowns}, {&positions, o.positions}, {&arcs, o.arcs}, {&components, o.components},
                      {&arcsFixed, o.arcsFixed}, {&edges, o.edges}, {&excludedPhase, o.excludedPhase},
                      {&excludedCode, o.excludedCode}, {&excludedDoppler, o.excludedDoppler}, {&arcSplits, o.arcSplits},
                      {&arcPairs, o.arcPairs}, {&readmitted, o.readmitted}, {&fixedEpochs, o.fixedEpochs},
                      {&residualTestFloats, o.residualTestFloats}, {&shortRunFloats, o.shortRunFloats}, {&segments, o.segments}})
    *a += b;
  largestUnknowns = std::max(largestUnknowns, o.largestUnknowns);
  if (o.factorNonZeros > factorNonZeros) {
    factorNonZeros = o.factorNonZeros;
    factorFlops = o.factorFlops;
    factorOrdering = o.factorOrdering;
  }
}

/** A built graph and the optimiser on it (the optimiser refers to the graph: destroy it first). */
class GssmSolver::Solution {
 public:
  std::unique_ptr<GssmGraph> graph;
  std::unique_ptr<Optimizer> optimizer;
  void reset() {
    optimizer.reset();
    graph.reset();
  }
};

GssmSolver::GssmSolver(const rtk::RtkOptions& rtkOptions, const GssmOptions& options, const rtk::MeasurementStore& store)
    : rtkOptions_(rtkOptions),
      options_(options),
      store_(store),
      builder_(rtkOptions, options, store),
      partialResolver_(PartialFixOptions{options.ratioThreshold, options.minSuccessRate, options.arCovarianceScale,
                                         options.minAmbiguities, options.maxConditionalSigma_cyc, 0.25}) {}

void GssmSolver::solveState(Solution& s) {
  s.reset();
  auto t0 = Clock::now();
  report_.components = builder_.updateGauge(state_);
  report_.gauge_s += secondsSince(t0);
  auto tPart = Clock::now();
  s.graph = std::make_unique<GssmGraph>();
  builder_.build(state_, *s.graph);
  report_.graph_s += secondsSince(tPart);
  tPart = Clock::now();
  OptimizerOptions oo;
  oo.ordering = options_.ordering;
  oo.maxIterations = options_.maxIterations;
  oo.absoluteStepTolerance = 1e-6;  // m and cycles: far below the noise
  // Start at Gauss-Newton: the problem is nearly linear from the filter's start (and re-solves
  // start at the last optimum); the default lambda_0 = 1e-6 max diag(H) damps the weak directions
  // (epochs held by the prior and motion alone) into extra iterations and rejected steps. A bad
  // step is still rejected and lambda raised (Nielsen: x2, x4, x8 ...: ~6 rejections to 1e-6).
  // Measured: open-sky 1 h identical .pos with 9 instead of 13 factorisations; canyon / severe
  // (seeds 1, 2) 10-20 % fewer iterations, positions within 0.45 mm, same fix status and
  // statistics; 24 h unchanged (its iterations are paced by the robust kernels: chord steps).
  oo.initialLambdaFactor = 1e-12;
  // Chord steps (OptimizerOptions::chordStepMax) below 1 cm / 1e-2 cycles (was 1 mm: 24 h open sky
  // 21 -> 14 factorisations over its 4 solves then). 1 cm against 1 mm (2026-12-25, .pos of 1 h
  // and 24 h open sky identical, 46 float-heavy runs the same metrics, Q everywhere the same,
  // positions within 4 cm on float epochs): factorisations 1 h 5 -> 3, 24 h 65 -> 43 (1.64 -> 1.22
  // s), kinematic-10hz-1h 159 -> 134, the 30 simulated runs 2319 -> 1719 for 4 % more assemblies.
  oo.chordStepMax = 1e-2;
  // Newton near the minimum: the Huber edges' exact curvature once steps are below 0.1 m (from the
  // filter's start they are metres, and the exact model overshoots). 24 h open sky: 23 -> 20 LM
  // iterations (its first solve 9 -> 7); the 9 float-heavy runs (with convergedStepMax in both)
  // 873 -> 683 assemblies, 633 -> 537 factorisations; .pos within 0.14 mm, the same Q everywhere.
  oo.exactCurvatureStepMax = 0.1;
  // Converged once an accepted step moves nothing by more than 0.1 mm (the .pos resolution): the
  // step that would confirm it (a chord solve and an assembly) is spared (1 h: the first solve 3 ->
  // 2 iterations).
  oo.convergedStepMax = 1e-4;
  s.optimizer = std::make_unique<Optimizer>(s.graph->graph, oo);
  // Re-solves change little (weights, a few SDs, held arcs): the previous solve's fill-reducing
  // ordering, restricted to this graph's unknowns, spares the nested dissection (1.7 s per solve
  // at 24 h of 1 Hz).
  if (!previousRank_.empty()) s.optimizer->useOrdering(mappedOrdering(*s.graph));
  report_.pattern_s += secondsSince(tPart);
  report_.build_s += secondsSince(t0);
  optimizeSolution(s);
}

bool GssmSolver::refreshState(Solution& s) {
  // In place when the gauge stays as it is (same roles and anchors): a reweighting pass changes
  // variance factors and excludes a few SDs; the graph keeps its vertices, H its pattern and the
  // optimiser its analysis (24 h of 1 Hz: 3 s of build, pattern and analysis per re-solve).
  if (!s.graph || !s.optimizer) return false;
  auto t0 = Clock::now();
  const std::vector<ArcRole> roles = state_.role;
  const std::vector<uint32_t> anchors = state_.anchor;
  report_.components = builder_.updateGauge(state_);
  report_.gauge_s += secondsSince(t0);
  if (state_.role != roles || state_.anchor != anchors) return false;
  return refreshAndOptimize(s, t0);
}

bool GssmSolver::refreshAndOptimize(Solution& s, Clock::time_point t0) {
  const auto tPart = Clock::now();
  Optimizer& optimizer = *s.optimizer;
  const bool ok = builder_.refresh(state_, *s.graph, [&optimizer](std::size_t index, std::unique_ptr<Edge> e) {
    return optimizer.replaceEdge(index, std::move(e));
  });
  report_.graph_s += secondsSince(tPart);
  report_.build_s += secondsSince(t0);
  if (!ok) return false;
  ++report_.refreshes;
  optimizeSolution(s);
  return true;
}

bool GssmSolver::pinHeldArcs(Solution& s) {
  // An AR round only turns free arcs into held ones (values anchor + integer): the solved graph is
  // kept and their vertices are pinned (NormalEquations: unit diagonal, zero step), so pattern,
  // ordering and analysis stay. Anything else (an arc without a vertex, a free arc held in the graph)
  // falls back to a rebuild.
  if (!s.graph || !s.optimizer) return false;
  const auto t0 = Clock::now();
  report_.components = builder_.updateGauge(state_);
  const GssmGraph& g = *s.graph;
  for (std::size_t a = 1; a < state_.numArcs(); ++a) {
    AmbiguityVertex* v = a < g.ambiguities.size() ? g.ambiguities[a] : nullptr;
    if ((v == nullptr) != (state_.role[a] == ArcRole::Unused)) return false;
    if (v && v->fixed() && state_.role[a] == ArcRole::Free) return false;
  }
  for (std::size_t a = 1; a < state_.numArcs(); ++a) {
    AmbiguityVertex* v = g.ambiguities[a];
    if (!v || v->fixed() || state_.role[a] == ArcRole::Free) continue;
    v->setValue(AmbiguityVertex::Value::Constant(state_.ambiguity_cyc[a]));
    v->setFixed(true);
  }
  report_.gauge_s += secondsSince(t0);
  // The Doppler and motion edges were linearised at the positions of the last build: made again at
  // the solved ones, as a rebuild would (the DD groups are unchanged).
  return refreshAndOptimize(s, t0);
}

void GssmSolver::optimizeSolution(Solution& s) {
  auto t0 = Clock::now();
  const OptimizationReport r = s.optimizer->optimize();
  report_.solve_s += secondsSince(t0);
  report_.analyze_s += r.analyze_s;
  report_.assemble_s += r.assemble_s;
  report_.factorize_s += r.factorize_s;
  report_.linearSolve_s += r.solve_s;
  report_.assemblies += r.assemblies;
  report_.factorizations += r.factorizations;
  const SparseCholesky& cholesky = s.optimizer->solver();
  rememberOrdering(*s.graph, cholesky.permutation());
  // The first analysis of a session computes the ordering; re-solves reuse it (mappedOrdering).
  if (cholesky.computedOrdering() >= 0) report_.factorOrdering = cholesky.computedOrdering();
  if (cholesky.factorNonZeros() > report_.factorNonZeros) {
    report_.factorNonZeros = cholesky.factorNonZeros();
    report_.factorFlops = cholesky.factorFlops();
  }
  ++report_.solves;
  report_.iterations += int(r.iterations.size());
  report_.unknowns = std::size_t(r.unknowns);
  for (const AmbiguityVertex* v : s.graph->ambiguities)  // pinned arcs keep an unknown in H: not counted
    if (v && v->fixed() && v->stateOffset() >= 0) --report_.unknowns;
  report_.largestUnknowns = std::max(report_.largestUnknowns, report_.unknowns);
  report_.finalCost = r.finalCost;
  report_.edges = s.graph->graph.edges().size();
  for (std::size_t p = 0; p < state_.positions_m.size(); ++p) state_.positions_m[p] = s.graph->positions[p]->value();
  report_.arcs = 0;
  for (std::size_t a = 1; a < state_.numArcs(); ++a) {
    const AmbiguityVertex* v = s.graph->ambiguities[a];
    if (!v) continue;
    ++report_.arcs;
    if (state_.role[a] == ArcRole::Free) state_.ambiguity_cyc[a] = v->cycles();
  }
}

std::vector<uint32_t> GssmSolver::unknownKeys(const GssmGraph& g) const {
  // Key of an unknown across rebuilds: 3 p + c for component c of position p, 3 n + a for arc a.
  const uint32_t n = uint32_t(g.positions.size());
  std::vector<uint32_t> key(std::size_t(g.graph.vertices().empty() ? 0 : unknownCount(g)), 0);
  for (uint32_t p = 0; p < n; ++p)
    if (g.positions[p]->stateOffset() >= 0)
      for (int c = 0; c < 3; ++c) key[std::size_t(g.positions[p]->stateOffset() + c)] = 3 * p + uint32_t(c);
  for (uint32_t a = 1; a < g.ambiguities.size(); ++a)
    if (g.ambiguities[a] && g.ambiguities[a]->stateOffset() >= 0) key[std::size_t(g.ambiguities[a]->stateOffset())] = 3 * n + a;
  return key;
}

void GssmSolver::rememberOrdering(const GssmGraph& g, const std::vector<int>& permutation) {
  const std::vector<uint32_t> key = unknownKeys(g);
  previousRank_.assign(3 * g.positions.size() + g.ambiguities.size(), -1);
  for (std::size_t k = 0; k < permutation.size(); ++k) previousRank_[key[std::size_t(permutation[k])]] = int(k);
}

std::vector<int> GssmSolver::mappedOrdering(const GssmGraph& g) const {
  // The unknowns in their previous elimination order; new ones (split arcs) last, by key.
  const std::vector<uint32_t> key = unknownKeys(g);
  std::vector<int> order(key.size());
  std::iota(order.begin(), order.end(), 0);
  auto rank = [&](int u) {
    const uint32_t k = key[std::size_t(u)];
    const int r = k < previousRank_.size() ? previousRank_[k] : -1;
    return std::make_pair(r < 0 ? INT_MAX : r, k);
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return rank(a) < rank(b); });
  return order;
}

bool GssmSolver::reweight(const Solution& s) {
  const GssmGraph& g = *s.graph;
  bool changed = false;
  const std::size_t n = state_.positions_m.size();
  // Per position and type: sum of squared whitened group norms and of their dimensions.
  std::vector<double> sumS[5], sumM[5];  // phase, code, Doppler, motion horizontal, vertical
  for (int t = 0; t < 5; ++t) {
    sumS[t].assign(n + 1, 0.0);
    sumM[t].assign(n + 1, 0.0);
  }
  Eigen::VectorXd r;
  std::vector<double> v;
  // Post-fit test on SD residuals with the common mode (receiver-clock-like, reference) removed
  // (groupPostfitResiduals of r_k = e_k - e_ref): the worst member beyond postfitSigmaFactor sigmas
  // is excluded; one a group's test took already in this pass is not counted twice.
  const auto excludeWorst = [&](const GssmMember* members, int t) {
    int worst = -1;
    double worstU = options_.postfitSigmaFactor;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (v[i] > worstU) {
        worstU = v[i];
        worst = int(i);
      }
    }
    if (worst < 0) return;
    uint8_t& bits = state_.excluded[state_.excludedIndex(members[worst].storeSat, members[worst].slot)];
    if (bits & kExcludedBit[t]) return;
    bits |= kExcludedBit[t];
    changed = true;
    ++(t == 0 ? report_.excludedPhase : t == 1 ? report_.excludedCode : report_.excludedDoppler);
  };
  for (const GssmGroup& grp : g.groups) {
    const int t = int(grp.type);
    const int m = grp.numMembers - 1;
    sumS[t][grp.position + 1] += grp.edge->squaredWhitenedNorm();
    sumM[t][grp.position + 1] += m;
    if (options_.postfitSigmaFactor <= 0 || grp.numMembers < 3 || (t == 2 && !options_.postfitDoppler)) continue;
    r.resize(m);
    grp.edge->evaluateError(r, nullptr);  // r_k = e_k - e_ref (phase, code) or model - measured (Doppler)
    groupPostfitResiduals(r, g.members.data() + grp.firstMember, v);
    excludeWorst(g.members.data() + grp.firstMember, t);
  }
  // Inter-system edges: into the pooled statistics, and their members tested together, each SD
  // less its system's bias (memberResiduals), so a system's lone satellite, which no group tests,
  // is tested too.
  std::vector<double> sd;
  for (const GssmCrossEdge& ce : g.crossEdges) {
    const auto& edge = static_cast<const InterSystemDifferenceEdge&>(*g.graph.edges()[ce.edgeIndex]);
    const int t = ce.phase ? 0 : 1;
    sumS[t][ce.position + 1] += edge.squaredWhitenedNorm();
    sumM[t][ce.position + 1] += edge.residualDimension();
    if (options_.postfitSigmaFactor <= 0 || ce.numMembers < 3) continue;
    edge.memberResiduals(sd);
    r.resize(Eigen::Index(sd.size()) - 1);
    for (std::size_t k = 1; k < sd.size(); ++k) r(Eigen::Index(k) - 1) = sd[0] - sd[k];  // as a group's, member 0 its reference
    groupPostfitResiduals(r, g.crossMembers.data() + ce.firstMember, v);
    excludeWorst(g.crossMembers.data() + ce.firstMember, t);
  }
  Eigen::VectorXd jerk(3);
  for (const GssmMotionEdge& me : g.motion) {
    const std::size_t p = me.position;
    const Edge& e = *g.graph.edges()[me.edgeIndex];
    e.evaluateError(jerk, nullptr);  // ENU
    e.noise().whiten(jerk);
    sumS[3][p + 1] += jerk(0) * jerk(0) + jerk(1) * jerk(1);
    sumM[3][p + 1] += 2;
    sumS[4][p + 1] += jerk(2) * jerk(2);
    sumM[4][p + 1] += 1;
  }
  // Variance factor of position p: the pooled ratio sum s / sum m over [p - W, p + W] (post-fit
  // whitened by the current factor, so it scales it), clamped to [1, cap].
  const std::size_t W = std::size_t(std::max(0, options_.reweightHalfWindow_epochs));
  for (int t = 0; t < 5; ++t) {
    if ((t == 2 && !options_.reweightDoppler) || (t >= 3 && !options_.reweightMotion)) continue;
    std::partial_sum(sumS[t].begin(), sumS[t].end(), sumS[t].begin());
    std::partial_sum(sumM[t].begin(), sumM[t].end(), sumM[t].begin());
    std::vector<float>& factor = t == 0 ? state_.phaseFactor : t == 1 ? state_.codeFactor : t == 2 ? state_.dopplerFactor
                                 : t == 3 ? state_.motionFactorH : state_.motionFactorV;
    for (std::size_t p = 0; p < n; ++p) {
      const std::size_t lo = p >= W ? p - W : 0, hi = std::min(n, p + W + 1);
      const double dm = sumM[t][hi] - sumM[t][lo];
      if (dm < (t >= 3 ? 2 : 3)) continue;
      const double ratio = (sumS[t][hi] - sumS[t][lo]) / dm;
      const double floor = t == 0 || t >= 3 ? 1.0 : std::min(1.0, options_.minCodeVarianceFactor);
      const double cap = t >= 3 ? options_.maxMotionVarianceFactor : options_.maxVarianceFactor;
      const float updated = float(std::clamp(double(factor[p]) * ratio, floor, cap));
      changed = changed || std::fabs(updated - factor[p]) > options_.reweightTolerance * factor[p];
      factor[p] = updated;
    }
  }
  return changed;
}

void ArcResidualSteps::collect(const GssmGraph& g, std::size_t numArcs) {
  // One residual per phase member, grouped by arc in group order (a counting sort: growing a
  // vector and stable_sort's buffer held ~150 MB at 24 h, on top of the solved graph and its factor).
  auto tested = [](const GssmGroup& grp) { return grp.type == GssmGroup::Phase && grp.numMembers >= 3; };
  arcStart_.assign(numArcs + 1, 0);
  for (const GssmGroup& grp : g.groups)
    if (tested(grp))
      for (std::size_t i = 0; i < grp.numMembers; ++i) ++arcStart_.at(g.members[grp.firstMember + i].arcId + 1);
  for (std::size_t a = 1; a < arcStart_.size(); ++a) arcStart_[a] += arcStart_[a - 1];
  res_.resize(arcStart_.back());
  next_.assign(arcStart_.begin(), arcStart_.end() - 1);
  for (const GssmGroup& grp : g.groups) {
    if (!tested(grp)) continue;
    const int m = grp.numMembers - 1;
    r_.resize(m);
    grp.edge->evaluateError(r_, nullptr);  // r_k = e_k - e_ref
    groupResidualsWithoutCommonMode(r_, g.members.data() + grp.firstMember, v_);
    for (int i = 0; i <= m; ++i) {
      const uint32_t member = uint32_t(grp.firstMember + std::size_t(i));
      res_[next_[g.members[member].arcId]++] = {grp.position, member, -v_[std::size_t(i)]};  // e_i - c
    }
  }
}

WhitenedSeries ArcResidualSteps::whitened(const GssmGraph& g) const {
  WhitenedSeries out;
  out.start = arcStart_.empty() ? std::vector<std::size_t>{0} : arcStart_;
  out.position.resize(res_.size());
  out.w.resize(res_.size());
  for (std::size_t i = 0; i < res_.size(); ++i) {
    out.position[i] = res_[i].position;
    out.w[i] = res_[i].e_m / g.members[res_[i].member].sigma_m;
  }
  return out;
}

std::vector<CorrelationSums> correlationSums(const WhitenedSeries& series, const std::vector<double>& time_s,
                                             double correlationTime_s) {
  const std::size_t n = time_s.size();
  std::vector<CorrelationSums> sums(n);
  const double lagMax = correlationTime_s - kCorrelationLagMargin_s;
  for (std::size_t a = 0; a + 1 < series.start.size(); ++a) {
    const std::size_t lo = series.start[a], hi = series.start[a + 1];
    for (std::size_t i = lo; i < hi; ++i) {
      const uint32_t p = series.position[i];
      if (p >= n) continue;
      double s = series.w[i] * series.w[i];
      for (std::size_t j = i + 1; j < hi && series.position[j] < n && time_s[series.position[j]] - time_s[p] < lagMax; ++j) {
        s += 2.0 * series.w[i] * series.w[j];
        sums[p].pairs += 1;
      }
      sums[p].s += s;
      sums[p].residuals += 1;
    }
  }
  return sums;
}

std::vector<double> correlatedVarianceFactors(const WhitenedSeries& series, const std::vector<double>& time_s,
                                              double correlationTime_s, double halfWindow_s) {
  const std::size_t n = time_s.size();
  std::vector<double> factor(n, 1.0);
  if (correlationTime_s <= 0 || n == 0) return factor;
  // Per position, then pooled over the window by prefix sums.
  const std::vector<CorrelationSums> sums = correlationSums(series, time_s, correlationTime_s);
  std::vector<CorrelationSums> prefix(n + 1);
  for (std::size_t p = 0; p < n; ++p) (prefix[p + 1] = prefix[p]) += sums[p];
  if (prefix[n].pairs == 0) return factor;
  std::size_t lo = 0, hi = 0;  // window [lo, hi) of positions (times increasing)
  for (std::size_t p = 0; p < n; ++p) {
    while (lo < p && time_s[lo] < time_s[p] - halfWindow_s) ++lo;
    if (hi < p + 1) hi = p + 1;
    while (hi < n && time_s[hi] <= time_s[p] + halfWindow_s) ++hi;
    factor[p] = (prefix[hi] - prefix[lo]).factor();
  }
  return factor;
}

ArcResidualSteps::Step ArcResidualSteps::best(const GssmGraph& g, uint32_t arc) const {
  Step out;
  if (std::size_t(arc) + 1 >= arcStart_.size()) return out;
  const Residual* res = res_.data() + arcStart_[arc];
  const std::size_t n = arcStart_[arc + 1] - arcStart_[arc];
  out.n = n;
  if (n == 0) return out;
  auto sigmaOf = [&](const Residual& x) { return g.members[x.member].sigma_m; };
  double sumE = 0, sumV = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sumE += res[i].e_m;
    sumV += sigmaOf(res[i]) * sigmaOf(res[i]);
  }
  // Best step: maximise |mean_after - mean_before| / (sigma sqrt(1/k + 1/(n-k))).
  double before = 0;
  const double sigma = std::sqrt(sumV / double(n));
  for (std::size_t k = 1; k < n; ++k) {
    before += res[k - 1].e_m;
    if (res[k].position == res[k - 1].position) continue;
    const double step = (sumE - before) / double(n - k) - before / double(k);
    const double score = std::fabs(step) / (sigma * std::sqrt(1.0 / double(k) + 1.0 / double(n - k)));
    if (score > out.score) {
      out.score = score;
      out.step_m = step;
      out.k = k;
    }
  }
  if (out.k > 0) {
    out.firstPositionAfter = res[out.k].position;
    out.lastPositionBefore = res[out.k - 1].position;
    out.memberAfter = res[out.k].member;
  }
  out.lastPosition = res[n - 1].position;
  return out;
}

std::size_t GssmSolver::splitArcs(const Solution& s) {
  const GssmGraph& g = *s.graph;
  ArcResidualSteps steps;  // local: its ~2M residuals at 24 h are freed before the re-solve
  steps.collect(g, state_.numArcs());
  std::size_t splits = 0;
  for (uint32_t arc = 1; arc < steps.numArcs(); ++arc) {
    const ArcResidualSteps::Step st = steps.best(g, arc);
    if (!ArcResidualSteps::splits(st, options_) || state_.role[arc] == ArcRole::Fixed) continue;
    // The later part becomes a new arc, its SD ambiguity shifted by the step (e = y - lambda N - rho).
    const uint32_t from = st.firstPositionAfter, to = st.lastPosition;
    const rtk::SatelliteRecord* any = nullptr;
    int slot = -1;
    for (std::size_t p = from; p <= to && slot < 0; ++p)
      for (const rtk::SatelliteRecord* sr = store_.begin(state_.storeEpochs[p]); sr != store_.end(state_.storeEpochs[p]); ++sr)
        for (int f = 0; f < store_.numFrequencies; ++f)
          if (state_.arcOf[state_.excludedIndex(std::size_t(sr - store_.sats.data()), f)] == arc) {
            any = sr;
            slot = f;
          }
    if (!any) continue;
    const uint32_t fresh = state_.addArc(state_.ambiguity_cyc[arc] + st.step_m / any->wavelength_m(slot));
    for (std::size_t p = from; p < state_.storeEpochs.size(); ++p) {
      bool seen = false;
      for (const rtk::SatelliteRecord* sr = store_.begin(state_.storeEpochs[p]); sr != store_.end(state_.storeEpochs[p]); ++sr) {
        uint32_t& a = state_.arcOf[state_.excludedIndex(std::size_t(sr - store_.sats.data()), slot)];
        if (a == arc) {
          a = fresh;
          seen = true;
        }
      }
      if (!seen && p > to) break;
    }
    ++splits;
  }
  report_.arcSplits += splits;
  return splits;
}

int GssmSolver::smallArWindow_positions() const {
  const std::size_t n = state_.times.size();
  if (options_.arSmallWindow_s <= 0 || n < 2) return 0;
  std::vector<double> steps(n - 1);
  for (std::size_t p = 1; p < n; ++p) steps[p - 1] = state_.times[p] - state_.times[p - 1];
  const double interval_s = gnss::medianInPlace(steps);
  const int positions = interval_s > 0 ? int(std::lround(options_.arSmallWindow_s / interval_s)) : 0;
  return positions >= 2 && positions < options_.arWindow_epochs ? positions : 0;
}

std::size_t GssmSolver::resolveAmbiguities(Solution& s) {
  const GssmGraph& g = *s.graph;
  const Marginals marginals = s.optimizer->marginals();
  // Candidates: free arcs of AR-eligible systems (GLONASS only with rtk.glonass_ar: else float),
  // in order of their first epoch in the graph.
  std::vector<uint32_t> firstPosition(state_.numArcs(), UINT32_MAX), lastPosition(state_.numArcs(), 0);
  std::vector<char> eligible(state_.numArcs(), 0);
  for (const GssmGroup& grp : g.groups)
    if (grp.phase)
      for (std::size_t i = 0; i < grp.numMembers; ++i) {
        const uint32_t a = g.members[grp.firstMember + i].arcId;
        firstPosition[a] = std::min(firstPosition[a], grp.position);
        lastPosition[a] = std::max(lastPosition[a], grp.position);
        eligible[a] = arEligibleSystem(rtkOptions_, gnss::GnssSystem(grp.system));
      }
  std::vector<uint32_t> free;
  std::vector<const Vertex*> freeVertices;
  for (uint32_t a = 1; a < state_.numArcs(); ++a)
    if (state_.role[a] == ArcRole::Free && g.ambiguities[a] && eligible[a]) {
      free.push_back(a);
      freeVertices.push_back(g.ambiguities[a]);
    }
  if (free.empty()) return 0;
  const std::vector<Eigen::MatrixXd> diag = marginals.blockDiagonal(freeVertices);
  std::vector<uint32_t> cands;
  std::vector<double> var(state_.numArcs(), 0.0);
  for (std::size_t i = 0; i < free.size(); ++i) {
    var[free[i]] = diag[i](0, 0);
    if (diag[i](0, 0) < options_.maxCandidateSigma_cyc * options_.maxCandidateSigma_cyc)
      cands.push_back(free[i]);
  }
  std::sort(cands.begin(), cands.end(), [&](uint32_t a, uint32_t b) { return firstPosition[a] < firstPosition[b]; });

  // LAMBDA sets: per epoch, the candidate arcs it observes (the filter's choice, with the batch
  // covariance; epochs whose set repeats are skipped), or time-ordered chunks of candidates.
  std::vector<std::vector<uint32_t>> sets;
  const std::size_t maxSet = std::size_t(std::max(options_.minAmbiguities, options_.maxAmbiguitySet));
  if (options_.arSets == GssmOptions::ArSets::Windows) {
    // Time-overlapping arcs: the candidates seen in [w, w + W), windows advancing by W / 2.
    const uint32_t n = uint32_t(state_.positions_m.size());
    std::vector<uint32_t> cur, last;
    for (int length : {options_.arWindow_epochs, smallArWindow_positions()}) {
      if (length <= 0) continue;
      const uint32_t W = uint32_t(std::max(2, length));
      last.clear();
      for (uint32_t w = 0; w < n; w += std::max(1u, W / 2)) {
        cur.clear();
        for (uint32_t a : cands)
          if (firstPosition[a] < w + W && lastPosition[a] >= w) cur.push_back(a);
        if (cur != last && !cur.empty()) sets.push_back(cur);
        last.swap(cur);
        if (w + W >= n) break;
      }
    }
  } else if (options_.arSets == GssmOptions::ArSets::Epochs) {
    std::vector<char> isCand(state_.numArcs(), 0);
    for (uint32_t a : cands) isCand[a] = 1;
    std::vector<uint32_t> cur, last;
    for (std::size_t gi = 0; gi <= g.groups.size(); ++gi) {
      const bool flush = gi == g.groups.size() || (gi > 0 && g.groups[gi].position != g.groups[gi - 1].position);
      if (flush && !cur.empty()) {
        std::sort(cur.begin(), cur.end());
        cur.erase(std::unique(cur.begin(), cur.end()), cur.end());
        if (cur != last) sets.push_back(cur);
        last.swap(cur);
        cur.clear();
      }
      if (gi == g.groups.size()) break;
      const GssmGroup& grp = g.groups[gi];
      if (!grp.phase) continue;
      for (std::size_t i = 0; i < grp.numMembers; ++i) {
        const uint32_t a = g.members[grp.firstMember + i].arcId;
        if (isCand[a]) cur.push_back(a);
      }
    }
  } else {
    for (std::size_t begin = 0; begin < cands.size(); begin += maxSet)
      sets.emplace_back(cands.begin() + long(begin), cands.begin() + long(std::min(cands.size(), begin + maxSet)));
  }

  std::size_t fixedNow = 0;
  comboTouched_.assign(state_.numArcs(), 0);
  for (std::vector<uint32_t>& set : sets) {
    // Arcs fixed by an earlier set of this round leave; the best-determined maxSet stay.
    set.erase(std::remove_if(set.begin(), set.end(), [&](uint32_t a) { return state_.role[a] != ArcRole::Free; }), set.end());
    if (set.size() > maxSet) {
      std::sort(set.begin(), set.end(), [&](uint32_t a, uint32_t b) { return var[a] < var[b]; });
      set.resize(maxSet);
    }
    if (int(set.size()) < options_.minAmbiguities) continue;
    std::vector<const Vertex*> vs;
    for (uint32_t a : set) vs.push_back(g.ambiguities[a]);
    const Eigen::MatrixXd Qall = marginals.jointCovariance(vs);
    if (options_.arPartial == GssmOptions::ArPartial::Decorrelated) {
      fixedNow += fixDecorrelated(set, Qall);
      continue;
    }
    std::vector<int> idx(set.size());
    std::iota(idx.begin(), idx.end(), 0);
    // Partial AR: drop the worst-determined arc until the set validates.
    while (int(idx.size()) >= options_.minAmbiguities) {
      const int k = int(idx.size());
      Eigen::MatrixXd Q(k, k);
      Eigen::VectorXd a(k);
      for (int i = 0; i < k; ++i) {
        const uint32_t arc = set[std::size_t(idx[std::size_t(i)])];
        a(i) = state_.ambiguity_cyc[arc] - state_.ambiguity_cyc[state_.anchor[arc]];  // relative to the pivot
        for (int j = 0; j < k; ++j) Q(i, j) = Qall(idx[std::size_t(i)], idx[std::size_t(j)]);
      }
      ++report_.lambdaCalls;
      const rtk::IntegerSolution sol = lambda_.solve(a, Q, 2);
      // Success rate with Q scaled by the best candidate's normalised squared norm when above 1: a
      // float that sits farther from its integers than Q says (time-correlated multipath, which the
      // batch averages as white noise) is less certain than Q says (the ratio is scale-free).
      double success = 0;
      if (sol.ok && sol.ratio() >= options_.ratioThreshold) {
        Eigen::MatrixXd L, Z;
        Eigen::VectorXd D;
        if (rtk::LambdaSolver::factorLtDL(Q, L, D)) {
          rtk::LambdaSolver::reduce(L, D, Z);
          success = rtk::LambdaSolver::bootstrapSuccessRate(D * std::max(1.0, sol.bestSquaredNorm / double(k)));
        }
      }
      if (sol.ok && sol.ratio() >= options_.ratioThreshold && success >= options_.minSuccessRate) {
        for (int i = 0; i < k; ++i) fixArc(set[std::size_t(idx[std::size_t(i)])], std::round(sol.best(i)), sol.ratio());
        fixedNow += std::size_t(k);
        break;
      }
      // Drop the worst-determined arc (largest marginal variance), or the one contributing most to
      // the best candidate's squared norm (a - a_int)^T Q^-1 (a - a_int) (a float disagreeing with
      // its covariance: multipath, a missed slip).
      int worst = 0;
      if (options_.dropByVariance || !sol.ok) {
        Eigen::VectorXd v(k);
        for (int i = 0; i < k; ++i) v(i) = var[set[std::size_t(idx[std::size_t(i)])]];
        v.maxCoeff(&worst);
      } else {
        const Eigen::VectorXd d = a - sol.best;
        const Eigen::VectorXd w = Q.ldlt().solve(d);
        (w.array() * d.array()).maxCoeff(&worst);
      }
      idx.erase(idx.begin() + worst);
    }
  }
  report_.arcsFixed += fixedNow;
  return fixedNow;
}

std::size_t GssmSolver::fixDecorrelated(const std::vector<uint32_t>& set, const Eigen::MatrixXd& Q) {
  const int k = int(set.size());
  Eigen::VectorXd a(k);
  for (int i = 0; i < k; ++i) {
    const uint32_t arc = set[std::size_t(i)];
    a(i) = state_.ambiguity_cyc[arc] - state_.ambiguity_cyc[state_.anchor[arc]];  // relative to the pivot
  }
  ++report_.lambdaCalls;
  PartialFix fix = partialResolver_.resolve(a, Q);
  if (!fix.ok) return 0;
  for (std::size_t r = 0; r < fix.resolved.size(); ++r) fixArc(set[std::size_t(fix.resolved[r])], fix.integers[r], fix.ratio);
  // Validated differences of two unresolved arcs (relative to one anchor): N_i - N_j = k.
  std::size_t pairs = 0;
  if (options_.arPairConstraints)
    for (const PartialFix::PairDifference& pd : fix.pairs) {
      const uint32_t i = set[std::size_t(pd.first)], j = set[std::size_t(pd.second)];
      if (state_.anchor[i] != state_.anchor[j]) {  // two components: a combination with their anchors' values
        fix.integerCombinations.push_back({{pd.first, pd.second}, {1, -1}, pd.integer});
        continue;
      }
      if (!state_.joinClusters(i, j, int64_t(pd.integer))) continue;
      for (uint32_t arc : {i, j}) state_.fixRatio[arc] = std::max(state_.fixRatio[arc], float(std::min(fix.ratio, 999.9)));
      ++pairs;
    }
  // Combinations of more arcs: sum c_i a_i = z with a_i = N_i - N_anchor(i) (anchors held), so
  // sum c_i N_i = z + sum c_i N_anchor(i).
  if (options_.arCombinationConstraints)
    for (const PartialFix::Combination& c : fix.integerCombinations) {
      // Windows overlap: a combination fixed by an earlier set of this round (from the same
      // marginals) could contradict this one, and two tight contradicting constraints warp the
      // solution; one combination per arc and round, the next round sees them in Q.
      bool touched = false;
      for (int i : c.arcs) touched = touched || comboTouched_[set[std::size_t(i)]];
      if (touched) continue;
      for (int i : c.arcs) comboTouched_[set[std::size_t(i)]] = 1;
      GssmState::IntegerCombination ic;
      ic.first = uint32_t(state_.combinationArcs.size());
      ic.size = uint16_t(c.arcs.size());
      ic.value_cyc = c.integer;
      for (std::size_t m = 0; m < c.arcs.size(); ++m) {
        const uint32_t arc = set[std::size_t(c.arcs[m])];
        state_.combinationArcs.push_back(arc);
        state_.combinationCoefficients.push_back(c.coefficients[m]);
        ic.value_cyc += double(c.coefficients[m]) * state_.ambiguity_cyc[state_.anchor[arc]];
      }
      state_.combinations.push_back(ic);
      ++pairs;
    }
  report_.arcPairs += pairs;
  return fix.resolved.size() + pairs + holdAnchoredClusters();
}

bool GssmSolver::graphArcsOfFilterFix(const GssmGraph& g, uint32_t storeEpoch, const rtk::FixedAmbiguity& f, uint32_t& a,
                                      uint32_t& b) const {
  if (!arEligibleSystem(rtkOptions_, f.sat.sys)) return false;
  a = b = 0;
  for (const rtk::SatelliteRecord* sr = store_.begin(storeEpoch); sr != store_.end(storeEpoch); ++sr) {
    const uint32_t arc = state_.arcOf[state_.excludedIndex(std::size_t(sr - store_.sats.data()), f.slot)];
    if (sr->sat == f.sat) a = arc;
    if (sr->sat == f.ref) b = arc;
  }
  if (a == 0 || b == 0 || a == b || a >= g.ambiguities.size() || b >= g.ambiguities.size()) return false;
  return g.ambiguities[a] && g.ambiguities[b] && state_.anchor[a] == state_.anchor[b];
}

std::size_t GssmSolver::adoptFilterFixes(Solution& s) {
  if (!forward_ || forward_->fixes.empty()) return 0;
  const GssmGraph& g = *s.graph;
  // The filter's arcs at the epoch of its fix, in the graph's arcs (which may have been split).
  struct Hypothesis {
    uint32_t a, b;  // a < b
    int32_t value;  // N_a - N_b
  };
  const std::vector<FilterFixSet> sets = filterFixSets(g);
  std::vector<Hypothesis> hyp;
  for (const FilterFixSet& set : sets)
    for (const FilterFixSet::Pair& p : set.pairs)
      if (!state_.sameCluster(p.a, p.b)) hyp.push_back(p.a < p.b ? Hypothesis{p.a, p.b, p.value} : Hypothesis{p.b, p.a, -p.value});
  std::sort(hyp.begin(), hyp.end(), [](const Hypothesis& x, const Hypothesis& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.value < y.value;
  });
  const Marginals marginals = s.optimizer->marginals();
  const double scale = std::max(1.0, options_.arCovarianceScale);
  std::size_t joined = 0;
  for (std::size_t i = 0; i < hyp.size();) {
    std::size_t e = i + 1;
    bool conflict = false;
    // (e advances outside the ||: once a conflict is seen the right operand is not evaluated, and
    // an e++ there hung the loop on the first pair with three hypotheses and a conflict.)
    for (; e < hyp.size() && hyp[e].a == hyp[i].a && hyp[e].b == hyp[i].b; ++e) conflict = conflict || hyp[e].value != hyp[i].value;
    const Hypothesis h = hyp[i];
    i = e;
    if (conflict || state_.sameCluster(h.a, h.b)) continue;  // the filter changed its mind: no hypothesis
    const AmbiguityVertex *va = g.ambiguities[h.a], *vb = g.ambiguities[h.b];
    double var = 0;
    if (va->fixed() && vb->fixed()) continue;
    if (va->fixed() || vb->fixed()) {
      var = marginals.covariance(va->fixed() ? *vb : *va)(0, 0);
    } else {
      const Eigen::MatrixXd Q = marginals.jointCovariance({va, vb});
      var = Q(0, 0) + Q(1, 1) - 2.0 * Q(0, 1);
    }
    const double d = va->cycles() - vb->cycles(), sigma = std::sqrt(std::max(var, 0.0) * scale);
    if (sigma > options_.filterFixMaxSigma_cyc || std::fabs(d - h.value) > options_.filterFixMaxOffset_cyc) continue;
    if (state_.joinClusters(h.a, h.b, h.value)) ++joined;
  }
  joined += adoptFilterFixSets(g, marginals, sets);
  report_.arcPairs += joined;
  return joined + (joined > 0 ? holdAnchoredClusters() : 0);
}

std::vector<GssmSolver::FilterFixSet> GssmSolver::filterFixSets(const GssmGraph& g) const {
  std::vector<FilterFixSet> sets;
  std::vector<gnss::SatId> sats;
  for (const rtk::TrajectoryEpoch& te : forward_->epochs) {
    if (te.numFix == 0 || te.storeEpoch >= store_.size()) continue;
    FilterFixSet set;
    set.ratio = te.ratio;
    sats.clear();
    for (uint32_t k = te.firstFix; k < te.firstFix + te.numFix && k < forward_->fixes.size(); ++k) {
      const rtk::FixedAmbiguity& f = forward_->fixes[k];
      if (!arEligibleSystem(rtkOptions_, f.sat.sys)) continue;
      if (std::find(sats.begin(), sats.end(), f.sat) == sats.end()) sats.push_back(f.sat);
      uint32_t a = 0, b = 0;
      if (graphArcsOfFilterFix(g, te.storeEpoch, f, a, b)) set.pairs.push_back({a, b, f.value_cyc});
    }
    set.satellites = int(sats.size());
    if (!set.pairs.empty()) sets.push_back(std::move(set));
  }
  return sets;
}

std::size_t GssmSolver::adoptFilterFixSets(const GssmGraph& g, const Marginals& marginals,
                                           const std::vector<FilterFixSet>& sets) {
  // A filter epoch's whole integer set, tested jointly against the graph's float: an isolated open
  // window of fresh arcs between canyons is fixed by the filter (forward and backward) but left
  // metres off by the graph, where the motion chain carries the canyons' bias into it; each pair is
  // then many cycles from the filter's integer (the pairwise test) while the set as a whole is one
  // position shift within the joint covariance: T = d^T (s C Q C^T)^-1 d <= chi2_m(p).
  if (options_.filterFixSetMinSatellites <= 0) return 0;
  const double scale = std::max(1.0, options_.arCovarianceScale);
  gnss::ChiSquareLimits limit(options_.filterFixSetProbability);
  std::size_t joined = 0;
  std::vector<uint32_t> a, b;
  std::vector<int32_t> value;
  std::vector<const Vertex*> vertices;
  std::vector<uint32_t> vertexArc;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    const FilterFixSet& set = sets[i];
    if (i > 0 && set.sameArcsAs(sets[i - 1])) continue;  // the previous epoch's set: tested already
    if (set.satellites < options_.filterFixSetMinSatellites) continue;
    a.clear(), b.clear(), value.clear();
    for (const FilterFixSet::Pair& p : set.pairs) a.push_back(p.a), b.push_back(p.b), value.push_back(p.value);
    // Pairs the graph's integers already relate must agree with them (else the set is refused) and
    // leave the test; the rest are tested together.
    bool conflict = false;
    std::size_t kept = 0;
    for (std::size_t j = 0; j < a.size(); ++j) {
      int64_t oa = 0, ob = 0;
      if (state_.clusterRoot(a[j], oa) == state_.clusterRoot(b[j], ob)) {
        conflict = conflict || oa - ob != value[j];
        continue;
      }
      a[kept] = a[j], b[kept] = b[j], value[kept] = value[j], ++kept;
    }
    if (conflict || kept == 0) continue;
    a.resize(kept), b.resize(kept), value.resize(kept);
    vertices.clear(), vertexArc.clear();
    const auto column = [&](uint32_t arc) {
      const AmbiguityVertex* v = g.ambiguities[arc];
      if (v->fixed()) return -1;
      for (std::size_t k = 0; k < vertexArc.size(); ++k)
        if (vertexArc[k] == arc) return int(k);
      vertices.push_back(v), vertexArc.push_back(arc);
      return int(vertexArc.size() - 1);
    };
    const int m = int(a.size());
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, 2 * m);
    Eigen::VectorXd d(m);
    for (int j = 0; j < m; ++j) {
      const int ca = column(a[std::size_t(j)]), cb = column(b[std::size_t(j)]);
      if (ca >= 0) C(j, ca) += 1.0;
      if (cb >= 0) C(j, cb) -= 1.0;
      d[j] = g.ambiguities[a[std::size_t(j)]]->cycles() - g.ambiguities[b[std::size_t(j)]]->cycles() - value[std::size_t(j)];
    }
    if (vertices.empty()) continue;
    const Eigen::MatrixXd Q = marginals.jointCovariance(vertices);
    const auto Cv = C.leftCols(Eigen::Index(vertices.size()));
    const Eigen::MatrixXd S = scale * (Cv * Q * Cv.transpose());
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
    if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff())) continue;
    const double T = d.dot(ldlt.solve(d));
    if (!(T <= limit.at(m))) continue;
    // The joined arcs carry the filter's ratio (the Q=1 label's ratio: the AR step that fixed them).
    for (int j = 0; j < m; ++j) {
      if (!state_.joinClusters(a[std::size_t(j)], b[std::size_t(j)], value[std::size_t(j)])) continue;
      ++joined;
      for (uint32_t arc : {a[std::size_t(j)], b[std::size_t(j)]})
        if (state_.fixRatio[arc] <= 0) state_.fixRatio[arc] = std::max(set.ratio, 1e-3f);
    }
  }
  return joined;
}

void GssmSolver::fixArc(uint32_t arc, double integer_cyc, double ratio) {
  state_.ambiguity_cyc[arc] = state_.ambiguity_cyc[state_.anchor[arc]] + integer_cyc;
  state_.role[arc] = ArcRole::Fixed;
  state_.fixRatio[arc] = float(std::min(ratio, 999.9));
  state_.joinClusters(arc, state_.anchor[arc], int64_t(integer_cyc));
}

std::size_t GssmSolver::holdAnchoredClusters() {
  std::size_t held = 0;
  for (uint32_t a = 1; a < state_.numArcs(); ++a) {
    if (state_.role[a] != ArcRole::Free) continue;
    const uint32_t anchor = state_.anchor[a];
    int64_t offA = 0, offAnchor = 0;
    if (anchor == 0 || state_.clusterRoot(a, offA) != state_.clusterRoot(anchor, offAnchor)) continue;
    // N_a - N_anchor = offA - offAnchor.
    state_.ambiguity_cyc[a] = state_.ambiguity_cyc[anchor] + double(offA - offAnchor);
    state_.role[a] = ArcRole::Fixed;
    ++held;
  }
  return held;
}

std::vector<rtk::CombinedEpoch> GssmSolver::output(Solution& s) {
  const GssmGraph& g = *s.graph;
  const std::size_t n = state_.positions_m.size();
  auto t0 = Clock::now();
  // Time-correlated phase errors (correlationTime_s): the covariance of a position the graph
  // averaged over correlated epochs as if independent is scaled by the residuals' long-run factor.
  std::vector<double> correlationFactor(n, 1.0);
  if (options_.correlationTime_s > 0 && n > 1) {
    std::vector<double> time_s(n);
    bool dense = false;  // any two positions closer than the correlation time
    for (std::size_t p = 0; p < n; ++p) {
      time_s[p] = state_.times[p] - state_.times[0];
      dense = dense || (p > 0 && time_s[p] - time_s[p - 1] < options_.correlationTime_s - kCorrelationLagMargin_s);
    }
    if (dense) {
      ArcResidualSteps steps;
      steps.collect(g, state_.numArcs());
      correlationFactor = correlatedVarianceFactors(steps.whitened(g), time_s, options_.correlationTime_s,
                                                    options_.correlationHalfWindow_s);
    }
  }
  const Marginals marginals = s.optimizer->marginals();
  const std::vector<const Vertex*> pv(g.positions.begin(), g.positions.end());
  std::vector<Eigen::MatrixXd> cov = marginals.blockDiagonal(pv);
  for (std::size_t p = 0; p < n && p < cov.size(); ++p) cov[p] *= correlationFactor[p];
  report_.marginals_s += secondsSince(t0);
  std::vector<int> fixedDds(n, 0), phaseDds(n, 0);
  std::vector<float> ratio(n, 1e9f);
  // Per position: satellites with a phase DD, and non-reference satellites of fixed DDs (an L1 and
  // an L2 DD of one satellite are one direction). The builder adds a position's groups together,
  // so one pair of scratch lists serves every position.
  std::vector<uint16_t> numSats(n, 0), numFixedSats(n, 0);
  std::vector<gnss::SatId> sats, fixedSats;
  std::size_t scratchPosition = n;
  const auto countDistinct = [](std::vector<gnss::SatId>& list, gnss::SatId sat, uint16_t& count) {
    if (std::find(list.begin(), list.end(), sat) != list.end()) return;
    list.push_back(sat);
    ++count;
  };
  // A fixed DD: both arcs held, or one integer cluster (their difference validated).
  auto fixedDd = [&](uint32_t arc, uint32_t refArc) {
    return (held(state_.role[arc]) && held(state_.role[refArc])) || state_.sameCluster(arc, refArc);
  };
  // The fixed DDs' agreement (GssmOptions::fixedResidualTestP): chi2 per position; the session's
  // level from the positions that pass every other test.
  std::vector<FixedDdResiduals> fixedResiduals(n);
  FixedDdTest residualTest(options_.fixedResidualTestP);
  Eigen::VectorXd scratch;
  for (const GssmGroup& grp : g.groups) {
    if (!grp.phase) continue;
    if (grp.position != scratchPosition) {
      if (scratchPosition != n && grp.position < scratchPosition)
        throw std::logic_error("GssmSolver::output: phase groups out of position order");
      scratchPosition = grp.position;
      sats.clear();
      fixedSats.clear();
    }
    // Float-only systems (GLONASS without rtk.glonass_ar) count neither as fixed nor as phase DDs.
    const bool countsForQ1 = arEligibleSystem(rtkOptions_, gnss::GnssSystem(grp.system));
    const GssmMember& ref = g.members[grp.firstMember];
    for (std::size_t i = 0; i < grp.numMembers; ++i) {
      const GssmMember& m = g.members[grp.firstMember + i];
      const gnss::SatId sat = store_.sats[m.storeSat].sat;
      countDistinct(sats, sat, numSats[grp.position]);
      if (i == 0 || !countsForQ1) continue;
      ++phaseDds[grp.position];
      if (!fixedDd(m.arcId, ref.arcId)) continue;
      ++fixedDds[grp.position];
      countDistinct(fixedSats, sat, numFixedSats[grp.position]);
      for (uint32_t a : {m.arcId, ref.arcId})
        if (state_.fixRatio[a] > 0) ratio[grp.position] = std::min(ratio[grp.position], state_.fixRatio[a]);
    }
    if (residualTest.enabled() && countsForQ1)
      fixedResiduals[grp.position].add(g, grp, [&](std::size_t k) { return fixedDd(g.members[grp.firstMember + k].arcId, ref.arcId); },
                                       scratch);
  }
  auto fixedBeforeResidualTest = [&](std::size_t p) {
    return meetsFixedLabelRules(options_, options_.maxFixedPositionSigma_m, numFixedSats[p], fixedDds[p], phaseDds[p], ratio[p], cov[p]);
  };
  if (residualTest.enabled())
    for (std::size_t p = 0; p < n; ++p)
      if (fixedBeforeResidualTest(p)) residualTest.observe(fixedResiduals[p]);
  std::vector<rtk::CombinedEpoch> out(n);
  report_.fixedEpochs = 0;
  report_.residualTestFloats = 0;
  report_.shortRunFloats = 0;
  std::vector<char> passes(n, 0);
  for (std::size_t p = 0; p < n; ++p) {
    passes[p] = fixedBeforeResidualTest(p) && residualTest.passes(fixedResiduals[p]);
    report_.residualTestFloats += fixedBeforeResidualTest(p) && !passes[p];
  }
  const std::vector<char> inRun = runsOfAtLeast(passes, std::size_t(std::max(1, options_.fixedMinRun)));
  for (std::size_t p = 0; p < n; ++p) {
    rtk::CombinedEpoch& c = out[p];
    c.time = state_.times[p];
    c.position_m = state_.positions_m[p];
    c.covariance_m2 = cov[p];
    c.numSats = int(numSats[p]);
    const bool fixed = passes[p] && inRun[p];
    report_.shortRunFloats += passes[p] && !fixed;
    c.status = fixed ? rtk::EpochStatus::Fixed : rtk::EpochStatus::Float;
    c.ratio = fixed ? ratio[p] : 0.0f;
    report_.fixedEpochs += fixed;
  }
  if (statusSink_) reportStatus(g, out);
  return out;
}

void GssmSolver::reportStatus(const GssmGraph& g, const std::vector<rtk::CombinedEpoch>& out) const {
  GssmStatusFiller filler;
  GssmEpochStatus es;
  std::size_t group = 0;
  for (std::size_t p = 0; p < out.size(); ++p) {
    es.epoch = out[p];
    es.storeEpoch = state_.storeEpochs[p];
    filler.fill(g, state_, store_, p, group, es);
    statusSink_(es);
  }
}

void GssmStatusFiller::fill(const GssmGraph& g, const GssmState& st, const rtk::MeasurementStore& store, std::size_t p,
                            std::size_t& group, GssmEpochStatus& es) {
  // Per position one status per store satellite and slot, filled from its phase and code groups.
  es.store = &store;
  es.sds.clear();
  const std::size_t e = st.storeEpochs[p];
  const rtk::SatelliteRecord* first = store.begin(e);
  const std::size_t firstRecord = std::size_t(first - store.sats.data());
  const int slots = std::max(store.numFrequencies, 1);
  for (const rtk::SatelliteRecord* sr = first; sr != store.end(e); ++sr)
    for (int f = 0; f < slots; ++f) {
      GssmSdStatus sd;
      sd.storeSat = uint32_t(sr - store.sats.data());
      sd.slot = uint8_t(f);
      const uint8_t bits = st.excluded[st.excludedIndex(sd.storeSat, f)];
      if (sr->slot[f].hasPhase() && (bits & (kExcludedPhase | kPhaseRejectedByFilter))) sd.phaseUsed = -1;
      if (sr->slot[f].hasCode() && (bits & (kExcludedCode | kCodeRejectedByFilter))) sd.codeUsed = -1;
      sd.arc = st.arcOf[st.excludedIndex(sd.storeSat, f)];
      es.sds.push_back(sd);
    }
  for (; group < g.groups.size() && g.groups[group].position == p; ++group) {
    const GssmGroup& grp = g.groups[group];
    if (grp.type == GssmGroup::Doppler) continue;
    const int m = grp.numMembers - 1;
    r_.resize(m);
    grp.edge->evaluateError(r_, nullptr);
    const GssmMember* members = g.members.data() + grp.firstMember;
    groupResidualsWithoutCommonMode(r_, members, v_);
    for (int i = 0; i <= m; ++i) {
      GssmSdStatus& sd = es.sds[(members[i].storeSat - firstRecord) * std::size_t(slots) + grp.slot];
      // v_i - c of the edge's residuals (modelled - measured): the measured - modelled is its negative.
      (grp.phase ? sd.phaseResidual_m : sd.codeResidual_m) = float(-v_[std::size_t(i)]);
      (grp.phase ? sd.phaseSigma_m : sd.codeSigma_m) = float(members[i].sigma_m);
      (grp.phase ? sd.phaseUsed : sd.codeUsed) = 1;
      if (!sd.hasRef || grp.phase) sd.refStoreSat = members[0].storeSat;
      sd.hasRef = true;
    }
  }
}

std::vector<rtk::CombinedEpoch> GssmSolver::solve(const rtk::FilterTrajectory& forward,
                                                  const std::vector<rtk::ArcInfo>& arcs) {
  report_ = GssmReport{};
  previousRank_.clear();
  forward_ = &forward;
  state_ = builder_.initialState(forward, arcs);
  report_.positions = state_.positions_m.size();
  if (state_.positions_m.empty()) return {};
  Solution s;
  // Float passes: split arcs at residual steps first (their residuals would inflate the variance
  // factors and trip the post-fit test), then reweight and test. A split adds vertices (rebuild);
  // a reweighting pass is applied to the solved graph in place when the gauge allows.
  int splitPasses = 0, reweights = 0;
  bool reweighted = false, retested = !(options_.useFilterRejections && options_.readmitSigmaFactor > 0);
  for (;;) {
    if (!reweighted || !refreshState(s)) solveState(s);
    reweighted = false;
    if (!retested) {  // the filter's gate rejections, tested once against the first float solution
      retested = true;  // (3 passes measured the same: the 30 simulated runs x1.00, Fujisawa 1 wrong fix)
      report_.readmitted = builder_.readmitFilterRejections(state_, *s.graph, options_.readmitSigmaFactor);
      if (report_.readmitted > 0) continue;
    }
    if (splitPasses < options_.maxSplitPasses) {
      ++splitPasses;
      // A re-solve follows whatever the split test finds (a rebuild, or the reweighting pass's
      // solve): the factor is not needed until then, and the test's residuals need not sit on it.
      if (reweights < options_.reweightPasses) s.optimizer->releaseFactor();
      if (splitArcs(s) > 0) continue;
      splitPasses = options_.maxSplitPasses;  // none found: no need to look again
    }
    if (reweights >= options_.reweightPasses) break;
    ++reweights;
    const bool moved = reweight(s);
    if (!moved) break;  // converged: its re-solve would move nothing
    s.optimizer->releaseFactor();  // re-solved next (in place or rebuilt)
    reweighted = true;
  }
  if (options_.ambiguityResolution)
    for (int round = 0; round < options_.maxArRounds; ++round) {
      const auto t0 = Clock::now();
      const std::size_t pairsBefore = report_.arcPairs;
      std::size_t fixedNow = resolveAmbiguities(s);
      if (options_.testFilterFixes) fixedNow += adoptFilterFixes(s);
      report_.ar_s += secondsSince(t0);
      ++report_.arRounds;
      if (fixedNow == 0) break;
      // New integer-cluster or combination constraints are edges: the graph is rebuilt for them.
      const bool newConstraints = report_.arcPairs != pairsBefore;
      if (newConstraints || !pinHeldArcs(s)) solveState(s);
    }
  forward_ = nullptr;
  return output(s);
}

}  // namespace gss::graph
