#include "gss/graph/gssm_window.h"

#include "arc_union.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "gss/graph/marginals.h"
#include "gss/graph/optimizer.h"
#include "gss/rtk/sd_measurement.h"

namespace gss::graph {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
bool held(ArcRole r) { return r == ArcRole::Pivot || r == ArcRole::Fixed; }
constexpr int kSlots = rtk::kMaxFreqSlots;

}  // namespace

/** A built window graph, its optimiser and (once asked) its marginals; destroyed in that order. */
class SlidingWindowSolver::Window {
 public:
  std::unique_ptr<GssmGraph> graph;
  std::unique_ptr<Optimizer> optimizer;
  std::unique_ptr<Marginals> marginals;
  Edge* prior = nullptr;
  Window() = default;
  ~Window() { reset(); }
  void reset() {
    marginals.reset();
    optimizer.reset();
    graph.reset();
    prior = nullptr;
  }
  const Marginals& marginalsAtSolution() {
    if (!marginals) marginals = std::make_unique<Marginals>(optimizer->marginals());
    return *marginals;
  }
};

namespace {
/** The window's motion model: its own starting PSDs and no motion reweighting (a window pools too
 *  few jerk residuals to loosen a stiff start at a turn before the epoch leaves it). */
GssmOptions windowModel(GssmOptions o) {
  o.jerkSqrtPsdH = o.windowJerkSqrtPsdH;
  o.jerkSqrtPsdV = o.windowJerkSqrtPsdV;
  o.reweightMotion = false;
  // Its bias vertices are not in the window's marginalisation.
  o.interSystemPhase = o.interSystemCode = o.interSystemWithoutDds = InterSystemPairs::Off;
  return o;
}
}  // namespace

SlidingWindowSolver::SlidingWindowSolver(const rtk::RtkOptions& rtkOptions, const GssmOptions& options,
                                         const rtk::MeasurementStore& store, const std::vector<rtk::ArcInfo>& arcs,
                                         int windowEpochs, rtk::ArcStartValues startValues, Sink sink)
    : rtkOptions_(rtkOptions),
      options_(windowModel(options)),
      store_(store),
      arcs_(arcs),
      startValues_(std::move(startValues)),
      sink_(std::move(sink)),
      correlation_(options.correlationHalfWindow_s),
      builder_(rtkOptions, options_, local_),
      resolver_(PartialFixOptions{options.ratioThreshold, options.minSuccessRate, options.arCovarianceScale,
                                  options.minAmbiguities, options.maxConditionalSigma_cyc, 0.25}),
      joinResolver_(PartialFixOptions{options.ratioThreshold, options.minSuccessRate, options.arCovarianceScale, 1,
                                      options.maxConditionalSigma_cyc, 0.25}),
      residualTest_(options.fixedResidualTestP) {
  if (windowEpochs < 3) throw std::invalid_argument("SlidingWindowSolver: the window needs at least 3 epochs");
  ring_.resize(std::size_t(windowEpochs));
  local_.basePosition_m = store.basePosition_m;
  local_.numFrequencies = store.numFrequencies;
}

SlidingWindowSolver::~SlidingWindowSolver() = default;

SlidingWindowSolver::ActiveArc* SlidingWindowSolver::findArc(uint32_t id) {
  for (ActiveArc& a : active_)
    if (a.id == id) return &a;
  return nullptr;
}

bool SlidingWindowSolver::livesLonger(const ActiveArc& x, const ActiveArc& y) const {
  // A stream does not know the future: an open arc outlives every ended one, and of open arcs the
  // one tracked longest so far (on canyon seeds 1-2, severe and Spirent its fix rates are nearer
  // the batch's than with the highest elevation at the newest epoch; doc/design.md "gss-window").
  const rtk::ArcInfo a = arcInfo(x.id), b = arcInfo(y.id);
  if (a.open != b.open) return a.open;
  return a.open ? a.numEpochs > b.numEpochs : a.lastEpoch > b.lastEpoch;
}

bool SlidingWindowSolver::endedBy(uint32_t arcId, uint32_t e) const {
  const rtk::ArcInfo a = arcInfo(arcId);
  return !a.open && a.lastEpoch <= e;
}

rtk::ArcInfo SlidingWindowSolver::arcInfo(uint32_t arcId) const {
  for (const ArcSegment& s : segments_)
    if (s.id == arcId) {
      rtk::ArcInfo a = arcs_[s.sessionArc - 1];
      a.numEpochs -= std::min(a.numEpochs, s.epochsBefore);
      if (s.lastEpoch != ArcSegment::kOpen) {
        a.open = false;
        a.lastEpoch = s.lastEpoch;
      }
      return a;
    }
  return arcs_[arcId - 1];
}

uint32_t SlidingWindowSolver::windowArcId(uint32_t sessionArc, uint32_t e) const {
  uint32_t id = sessionArc, from = 0;
  for (const ArcSegment& s : segments_)
    if (s.sessionArc == sessionArc && s.firstEpoch <= e && s.firstEpoch >= from) {
      id = s.id;
      from = s.firstEpoch;
    }
  return id;
}

std::size_t SlidingWindowSolver::oldestStoreEpoch() const {
  return count_ ? ring_[head_].storeEpoch : std::numeric_limits<std::size_t>::max();
}

SlidingWindowSolver::Lattice* SlidingWindowSolver::findLattice(uint32_t id) {
  for (Lattice& l : lattices_)
    if (l.id == id) return &l;
  return nullptr;
}

void SlidingWindowSolver::addEpoch(const rtk::FilterTrajectory& forward, std::size_t index) {
  const rtk::TrajectoryEpoch& te = forward.epochs.at(index);
  if (te.status == rtk::EpochStatus::None || te.storeEpoch >= store_.size()) return;
  if (count_ == ring_.size()) slide();
  WindowEpoch& w = ring_[(head_ + count_) % ring_.size()];
  ++count_;
  ++report_.epochsIn;
  w.sequence = nextSequence_++;
  w.storeEpoch = te.storeEpoch;
  w.time = store_.epoch(te.storeEpoch).solutionTime;
  w.position_m = w.filterPosition_m = te.bestPosition();
  w.phaseFactor = w.codeFactor = 1.0f;
  w.initialCode = w.sequence < uint64_t(std::max(0, rtkOptions_.codeRatioInitEpochs));
  const rtk::SatelliteRecord* first = store_.begin(te.storeEpoch);
  w.excluded.assign(std::size_t(store_.end(te.storeEpoch) - first) * kSlots, 0);
  // The filter's innovation gate (against its prediction) screens NLOS phase and code outliers.
  if (options_.useFilterRejections)
    for (uint32_t k = te.firstDd; k < te.firstDd + te.numDd && k < forward.dds.size(); ++k) {
      const rtk::DdRecord& d = forward.dds[k];
      if (!d.rejected || d.doppler) continue;
      for (const rtk::SatelliteRecord* s = first; s != store_.end(te.storeEpoch); ++s)
        if (s->sat == d.sat) w.excluded[std::size_t(s - first) * kSlots + d.slot] |= d.phase ? kExcludedPhase : kExcludedCode;
    }
  if (count_ == ring_.size()) slide();
}

void SlidingWindowSolver::finish() {
  while (count_ > 0) slide();
}

void SlidingWindowSolver::prepareState(Window& previous) {
  previous.reset();  // its DD edges read satellite positions in local_'s records, rewritten below
  // The window's epochs as a small store (record indices local), so that GssmBuilder reads only them.
  local_.epochs.clear();
  local_.sats.clear();
  state_.storeEpochs.resize(count_);
  state_.times.resize(count_);
  state_.positions_m.resize(count_);
  state_.filterPositions_m.resize(count_);
  state_.phaseFactor.resize(count_);
  state_.codeFactor.resize(count_);
  state_.dopplerFactor.assign(count_, 1.0f);
  state_.motionFactorH.assign(count_, 1.0f);  // the window keeps its jerk PSDs (windowJerkSqrtPsdH/V)
  state_.motionFactorV.assign(count_, 1.0f);
  state_.excluded.clear();
  state_.arcOf.clear();
  for (std::size_t i = 0; i < count_; ++i) {
    const WindowEpoch& w = at(i);
    rtk::EpochRecord rec = store_.epoch(w.storeEpoch);
    rec.firstSat = uint32_t(local_.sats.size());
    local_.epochs.push_back(rec);
    state_.storeEpochs[i] = uint32_t(i);
    state_.times[i] = w.time;
    state_.positions_m[i] = w.position_m;
    state_.filterPositions_m[i] = w.filterPosition_m;
    state_.phaseFactor[i] = w.phaseFactor;
    state_.codeFactor[i] = w.codeFactor;
    const rtk::SatelliteRecord* first = store_.begin(w.storeEpoch);
    for (const rtk::SatelliteRecord* s = first; s != store_.end(w.storeEpoch); ++s) {
      local_.sats.push_back(*s);
      const bool usable = graphUsesSystem(rtkOptions_, s->sat.sys);
      for (int f = 0; f < kSlots; ++f) {
        state_.excluded.push_back(w.excluded[std::size_t(s - first) * kSlots + std::size_t(f)]);
        const rtk::SlotObservation& o = s->slot[f];
        uint32_t local = 0;
        if (usable && f < store_.numFrequencies && o.arcId != 0 && o.arcId <= arcs_.size() && o.hasPhase() && o.hasCode()) {
          const uint32_t id = segments_.empty() ? o.arcId : windowArcId(o.arcId, w.storeEpoch);
          if (!findArc(id)) {
            ActiveArc a;
            a.id = id;
            const double init = (id & kSplitArcBit) ? NAN : startValues_.value_cyc(id);
            a.value_cyc = std::isfinite(init) ? init : rtk::sdInitialBias_cyc(*s, f);
            a.arEligible = arEligibleSystem(rtkOptions_, s->sat.sys);
            active_.push_back(a);
          }
          local = uint32_t(findArc(id) - active_.data()) + 1;
        }
        state_.arcOf.push_back(local);
      }
    }
  }
  // The session's first epochs: code weighted with the filter's ratio where the graph's is weaker.
  for (std::size_t i = 0; i < count_; ++i)
    if (at(i).initialCode) {
      const double r = rtkOptions_.codePhaseRatio / builder_.codePhaseRatioAt(state_, i);
      if (r < 1.0) state_.codeFactor[i] *= float(r * r);
    }
  const std::size_t numArcs = active_.size() + 1;
  state_.ambiguity_cyc.assign(numArcs, 0.0);
  state_.role.assign(numArcs, ArcRole::Unused);
  state_.anchor.assign(numArcs, 0);
  state_.fixRatio.assign(numArcs, 0.0f);
  state_.arcEpochs.assign(numArcs, 0);
  state_.clusterParent.resize(numArcs);
  std::iota(state_.clusterParent.begin(), state_.clusterParent.end(), 0u);
  state_.clusterOffset_cyc.assign(numArcs, 0);
  report_.maxActiveArcs = std::max(report_.maxActiveArcs, active_.size());
}

void SlidingWindowSolver::removeLatticeShift(uint32_t lattice) {
  std::vector<int> shifted;
  int offset = 0;
  for (const PriorKey& k : priorKeys_) {
    if (!k.position) {
      const ActiveArc* a = findArc(uint32_t(k.key));
      if (a && a->lattice == lattice) shifted.push_back(offset);
    }
    offset += k.position ? 3 : 1;
  }
  if (!shifted.empty()) removeCommonShift(priorH_, priorB_, shifted);
}

void SlidingWindowSolver::updateGauge() {
  // Components: arcs linked by the window's DD phase groups (one (system, slot) each), and the
  // arcs of one lattice in the prior (the prior couples them).
  const std::size_t numLocal = active_.size() + 1;
  ArcUnion uf;
  uf.reset(numLocal);
  for (ActiveArc& a : active_) a.inGroups = false;
  for (std::size_t i = 0; i < active_.size(); ++i) state_.role[i + 1] = ArcRole::Free;  // groupMembers: arc exists
  for (std::size_t p = 0; p < count_; ++p)
    for (int sys = 0; sys < gnss::kNumSystems; ++sys) {
      const auto s = gnss::GnssSystem(sys);
      if (!graphUsesSystem(rtkOptions_, s)) continue;
      for (int f = 0; f < store_.numFrequencies; ++f) {
        builder_.groupMembers(state_, p, s, f, true, members_);
        if (members_.size() < 2) continue;
        for (const GssmMember& m : members_) {
          active_[m.arcId - 1].inGroups = true;
          ++state_.arcEpochs[m.arcId];
          uf.join(m.arcId, members_.front().arcId);
        }
      }
    }
  for (uint32_t l = 1; l < numLocal; ++l)
    for (uint32_t k = l + 1; k < numLocal && active_[l - 1].inPrior; ++k)
      if (active_[k - 1].inPrior && active_[k - 1].lattice == active_[l - 1].lattice) {
        uf.join(l, k);
        break;
      }
  // Components with prior arcs first: re-gauging one may release held arcs elsewhere.
  std::vector<uint32_t> order;
  std::vector<char> hasPrior(numLocal, 0);
  for (uint32_t l = 1; l < numLocal; ++l)
    if (active_[l - 1].inGroups || active_[l - 1].inPrior) {
      order.push_back(l);
      if (active_[l - 1].inPrior) hasPrior[uf.find(l)] = 1;
    }
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const uint32_t ra = uf.find(a), rb = uf.find(b);
    return hasPrior[ra] != hasPrior[rb] ? hasPrior[ra] > hasPrior[rb] : ra < rb;
  });
  auto heldIn = [&](uint32_t lattice) {
    std::size_t n = 0;
    for (const ActiveArc& a : active_) n += a.lattice == lattice && held(a.role);
    return n;
  };
  auto eraseLattice = [&](uint32_t l) {
    lattices_.erase(std::remove_if(lattices_.begin(), lattices_.end(), [&](const Lattice& x) { return x.id == l; }),
                    lattices_.end());
  };
  std::vector<uint32_t> lats;
  for (std::size_t b = 0; b < order.size();) {
    const uint32_t root = uf.find(order[b]);
    std::size_t e = b;
    while (e < order.size() && uf.find(order[e]) == root) ++e;
    lats.clear();
    for (std::size_t i = b; i < e; ++i) {
      const uint32_t l = active_[order[i] - 1].lattice;
      if (l != 0 && std::find(lats.begin(), lats.end(), l) == lats.end()) lats.push_back(l);
    }
    uint32_t keep = lats.empty() ? 0 : lats.front();
    for (uint32_t l : lats)
      if (heldIn(l) > heldIn(keep)) keep = l;
    // Several lattices linked: the others' prior keeps only differences, their held arcs go free.
    for (uint32_t l : lats) {
      if (l == keep) continue;
      removeLatticeShift(l);
      for (ActiveArc& a : active_)
        if (a.lattice == l) {
          if (held(a.role)) a.role = ArcRole::Free;
          a.lattice = keep;
        }
      eraseLattice(l);
      ++report_.latticeMerges;
    }
    ActiveArc* longest = nullptr;
    bool anyHeld = false;
    for (std::size_t i = b; i < e; ++i) {
      ActiveArc& a = active_[order[i] - 1];
      anyHeld = anyHeld || held(a.role);
      if (!longest || livesLonger(a, *longest)) longest = &a;
    }
    if (!anyHeld) {
      // No held arc in the component: with prior arcs (all of the lattice's) the prior was relative
      // to a pivot that has ended: keep its differences only and re-originate the lattice (held
      // arcs of it elsewhere, not in the window, go free); without, a new lattice.
      if (keep != 0 && hasPrior[root]) {
        removeLatticeShift(keep);
        for (ActiveArc& a : active_)
          if (a.lattice == keep && held(a.role)) a.role = ArcRole::Free;
        ++report_.handovers;
      } else {
        keep = nextLattice_++;
        lattices_.push_back({keep, 0.0});
      }
      longest->role = ArcRole::Pivot;
      findLattice(keep)->origin_cyc = longest->value_cyc;
    }
    for (std::size_t i = b; i < e; ++i) {
      ActiveArc& a = active_[order[i] - 1];
      a.lattice = keep;
      if (a.role == ArcRole::Unused) a.role = ArcRole::Free;
    }
    b = e;
  }
  // The builder's view: a vertex for every arc in a group or in the prior.
  for (std::size_t i = 0; i < active_.size(); ++i) {
    const ActiveArc& a = active_[i];
    state_.ambiguity_cyc[i + 1] = a.value_cyc;
    state_.role[i + 1] = (a.inGroups || a.inPrior) ? a.role : ArcRole::Unused;
    state_.fixRatio[i + 1] = a.fixRatio;
  }
}

void SlidingWindowSolver::solveWindow(Window& w) {
  auto t0 = Clock::now();
  prepareState(w);
  updateGauge();
  w.graph = std::make_unique<GssmGraph>();
  builder_.build(state_, *w.graph);
  GssmGraph& g = *w.graph;
  if (!priorKeys_.empty() && priorH_.size() > 0 && priorH_.diagonal().maxCoeff() > 0) {
    std::vector<Vertex*> vs;
    for (const PriorKey& k : priorKeys_) {
      Vertex* v = nullptr;
      if (k.position) {
        const uint64_t i = k.key - at(0).sequence;
        if (k.key >= at(0).sequence && i < count_) v = g.positions[std::size_t(i)];
      } else if (const ActiveArc* a = findArc(uint32_t(k.key))) {
        v = g.ambiguities[std::size_t(a - active_.data()) + 1];
      }
      if (!v) throw std::logic_error("SlidingWindowSolver: a prior unknown has no vertex in the window");
      vs.push_back(v);
    }
    w.prior = g.graph.addEdge<MarginalPriorEdge>(vs, priorH_, priorB_, priorX0_);
  }
  OptimizerOptions oo;
  oo.ordering = options_.ordering;
  oo.maxIterations = options_.maxIterations;
  oo.absoluteStepTolerance = 1e-6;  // m and cycles: far below the noise
  w.optimizer = std::make_unique<Optimizer>(g.graph, oo);
  report_.build_s += secondsSince(t0);
  t0 = Clock::now();
  const OptimizationReport r = w.optimizer->optimize();
  report_.solve_s += secondsSince(t0);
  ++report_.solves;
  report_.iterations += r.iterations.size();
  report_.maxUnknowns = std::max(report_.maxUnknowns, std::size_t(r.unknowns));
  for (std::size_t i = 0; i < count_; ++i) at(i).position_m = g.positions[i]->value();
  for (std::size_t i = 0; i < active_.size(); ++i)
    if (const AmbiguityVertex* v = g.ambiguities[i + 1]; v && !v->fixed()) active_[i].value_cyc = v->cycles();
}

std::size_t SlidingWindowSolver::splitArcs(const Window& w) {
  const GssmGraph& g = *w.graph;
  steps_.collect(g, active_.size() + 1);
  // One split per pass, the arc with the largest score: a step in the newest epochs is shared out
  // by their weakly held positions (G11's 4-cycle slip in the unit test left 0.41-0.46 m on its
  // arcs and -0.52 m on two others'), and the re-solve after the worst split puts the rest back.
  // Causal conditions (degraded Spirent, window 90, rtk.slip_doppler 5, seeds 1 / 2 / 3, 3-D RMS;
  // no splitting: 1.50 (45 wrong fixes) / 1.35 / 0.71 m): windowSplitMinEpochsAfter epochs after the
  // step, since the newest epoch ends every series and its position is held by the motion model
  // alone (1 epoch: 1.48 / 1.41 / 0.47 m, 2: 0.91 / 1.37 / 0.51 m, 3 missed seed 1's E31 slip: 45
  // wrong fixes); and the step after the early reweighting position (earlyReweightPosition): the
  // epochs before it have had their variance factors and post-fit exclusions updated, the later
  // ones not, so a step at that boundary is the IRLS state, not the arc (without this rule chains
  // of splits formed there, one per slide; 0.90 / 0.93 / 0.96 m: on these seeds a trade, kept for
  // the mechanism).
  uint32_t local = 0;
  ArcResidualSteps::Step st;
  for (uint32_t a = 1; a <= active_.size(); ++a) {
    const ArcResidualSteps::Step s = steps_.best(g, a);
    const double minStep_m = active_[a - 1].role == ArcRole::Fixed ? options_.windowFixedSplitMinStep_m : options_.splitMinStep_m;
    if (ArcResidualSteps::splits(s, options_, minStep_m) && s.n - s.k >= std::size_t(std::max(1, options_.windowSplitMinEpochsAfter)) &&
        s.firstPositionAfter > earlyReweightPosition() && s.score > st.score) {
      st = s;
      local = a;
    }
  }
  if (local == 0) return 0;
  // Held and fixed arcs too: their integer was validated on the epochs before the step (the
  // global graph splits before AR, the window after an arc may have been fixed for many slides).
  const ActiveArc old = active_[local - 1];
  auto seg = std::find_if(segments_.begin(), segments_.end(), [&](const ArcSegment& x) { return x.id == old.id; });
  if (seg == segments_.end()) seg = segments_.insert(segments_.end(), ArcSegment{old.id, old.id, 0, ArcSegment::kOpen, 0});
  seg->lastEpoch = at(st.lastPositionBefore).storeEpoch;
  ArcSegment fresh;
  fresh.id = nextSplitArc_++;
  fresh.sessionArc = seg->sessionArc;
  fresh.firstEpoch = at(st.firstPositionAfter).storeEpoch;
  const uint32_t total = arcs_[fresh.sessionArc - 1].numEpochs, after = uint32_t(st.n - st.k);
  fresh.epochsBefore = total - std::min(total, after);
  segments_.push_back(fresh);
  // The later part, shifted by the step (e = y - lambda N - rho), free; its lattice from the gauge.
  const GssmMember& m = g.members[st.memberAfter];
  ActiveArc a;
  a.id = fresh.id;
  a.value_cyc = old.value_cyc + st.step_m / local_.sats[m.storeSat].wavelength_m(int(m.slot));
  a.arEligible = old.arEligible;
  active_.push_back(a);
  ++report_.arcSplits;
  return 1;
}

std::size_t SlidingWindowSolver::resolveAmbiguities(Window& w) {
  const GssmGraph& g = *w.graph;
  std::vector<uint32_t> free;
  std::vector<const Vertex*> freeVertices;
  std::size_t fixedArcs = 0;
  for (std::size_t i = 0; i < active_.size(); ++i) {
    fixedArcs += active_[i].role == ArcRole::Fixed && g.ambiguities[i + 1];
    if (active_[i].role == ArcRole::Free && active_[i].arEligible && g.ambiguities[i + 1] &&
        !g.ambiguities[i + 1]->fixed() && findLattice(active_[i].lattice)) {
      free.push_back(uint32_t(i));
      freeVertices.push_back(g.ambiguities[i + 1]);
    }
  }
  // Fewer free arcs than a validated set needs may still join a window whose integers are already
  // validated (a new satellite while the rest is fixed), set by set of at least one.
  auto joining = [&](std::size_t n) { return int(n) < options_.minAmbiguities && int(fixedArcs) >= options_.minAmbiguities; };
  if (free.empty() || (int(free.size()) < options_.minAmbiguities && !joining(free.size()))) return 0;
  const Marginals& marginals = w.marginalsAtSolution();
  const std::vector<Eigen::MatrixXd> diag = marginals.blockDiagonal(freeVertices);
  // Window positions each arc is seen in (arcs only in the prior: none, they go with the first set).
  std::vector<uint32_t> first(active_.size(), 0), last(active_.size(), 0);
  std::vector<char> seen(active_.size(), 0);
  for (const GssmGroup& grp : g.groups)
    if (grp.type == GssmGroup::Phase)
      for (std::size_t i = 0; i < grp.numMembers; ++i) {
        const uint32_t k = g.members[grp.firstMember + i].arcId - 1;
        first[k] = seen[k] ? std::min(first[k], grp.position) : grp.position;
        last[k] = std::max(last[k], grp.position);
        seen[k] = 1;
      }
  std::vector<double> var(active_.size(), 0.0);
  std::vector<uint32_t> cands;
  for (std::size_t k = 0; k < free.size(); ++k) {
    var[free[k]] = diag[k](0, 0);
    if (diag[k](0, 0) < options_.maxCandidateSigma_cyc * options_.maxCandidateSigma_cyc) cands.push_back(free[k]);
  }
  // Sets as the global graph's: the candidates overlapping [w0, w0 + W) of the window, W =
  // ar_window, advancing by W / 2 (a long window's one set would carry its worst arcs into every
  // candidate); the best-determined maxSet of each.
  const uint32_t W = uint32_t(std::max(2, options_.arWindow_epochs)), n = uint32_t(count_);
  const std::size_t maxSet = std::size_t(std::max(options_.minAmbiguities, options_.maxAmbiguitySet));
  std::size_t fixedNow = 0;
  std::vector<uint32_t> set, previous;
  for (uint32_t w0 = 0;; w0 += std::max(1u, W / 2)) {
    set.clear();
    for (uint32_t k : cands)
      if (active_[k].role == ArcRole::Free && first[k] < w0 + W && last[k] >= w0) set.push_back(k);
    if (!set.empty() && set != previous) {
      previous = set;
      std::sort(set.begin(), set.end(), [&](uint32_t x, uint32_t y) { return var[x] < var[y]; });
      if (set.size() > maxSet) set.resize(maxSet);
      if (int(set.size()) >= options_.minAmbiguities || joining(set.size())) {
        std::vector<const Vertex*> vs;
        Eigen::VectorXd a(long(set.size()));
        for (std::size_t k = 0; k < set.size(); ++k) {
          const ActiveArc& arc = active_[set[k]];
          vs.push_back(g.ambiguities[set[k] + 1]);
          a(long(k)) = arc.value_cyc - findLattice(arc.lattice)->origin_cyc;  // relative to the lattice's origin
        }
        const Eigen::MatrixXd Q = marginals.jointCovariance(vs);
        ++report_.lambdaCalls;
        const PartialFix fix = (joining(set.size()) ? joinResolver_ : resolver_).resolve(a, Q);
        if (fix.ok)
          for (std::size_t r = 0; r < fix.resolved.size(); ++r) {
            ActiveArc& arc = active_[set[std::size_t(fix.resolved[r])]];
            arc.value_cyc = findLattice(arc.lattice)->origin_cyc + fix.integers[r];
            arc.role = ArcRole::Fixed;
            arc.fixRatio = float(std::min(fix.ratio, 999.9));
            ++fixedNow;
            ++fixedArcs;
          }
      }
    }
    if (w0 + W >= n) break;
  }
  report_.arcsFixed += fixedNow;
  return fixedNow;
}

bool SlidingWindowSolver::reweightedAt(std::size_t position) const {
  // An epoch is reweighted reweightPasses times, as by the global graph's passes (an update at
  // every slide compounds: N - 1 factor updates and post-fit exclusions per epoch gave suburban
  // N = 30 a wrong fix): at window position 1 (its last solve before output) and, for a second
  // pass, at max(2, N / 4) (at N / 2: canyon N = 10 one wrong fix, 1.10 m).
  return (options_.reweightPasses >= 1 && position == 1) || (options_.reweightPasses >= 2 && position == earlyReweightPosition());
}

void SlidingWindowSolver::reweight(const Window& w) {
  const GssmGraph& g = *w.graph;
  const std::size_t n = count_;
  // Per position and type (phase, code): sum of squared whitened group norms and of dimensions.
  sumS_.assign(2 * (n + 1), 0.0);
  sumM_.assign(2 * (n + 1), 0.0);
  Eigen::VectorXd r;
  for (const GssmGroup& grp : g.groups) {
    if (grp.type == GssmGroup::Doppler) continue;
    const int t = grp.type == GssmGroup::Phase ? 0 : 1, m = grp.numMembers - 1;
    sumS_[std::size_t(t) * (n + 1) + grp.position + 1] += grp.edge->squaredWhitenedNorm();
    sumM_[std::size_t(t) * (n + 1) + grp.position + 1] += m;
    if (options_.postfitSigmaFactor <= 0 || grp.numMembers < 3 || !reweightedAt(grp.position)) continue;
    // Post-fit test as the global graph's: SD residuals with the group's common mode removed,
    // v_ref = 0, v_k = -r_k, c = sum v_i / s_i^2 / sum 1 / s_i^2, u_i = |v_i - c| / s_i; the worst
    // beyond postfitSigmaFactor is excluded for that epoch.
    r.resize(m);
    grp.edge->evaluateError(r, nullptr);
    groupPostfitResiduals(r, g.members.data() + grp.firstMember, postfitU_);
    int worst = -1;
    double worstU = options_.postfitSigmaFactor;
    for (int i = 0; i <= m; ++i) {
      if (postfitU_[std::size_t(i)] > worstU) {
        worstU = postfitU_[std::size_t(i)];
        worst = i;
      }
    }
    if (worst < 0) continue;
    const GssmMember& bad = g.members[grp.firstMember + std::size_t(worst)];
    // The local record index -> the window epoch's own record index.
    WindowEpoch& we = at(grp.position);
    const std::size_t k = bad.storeSat - local_.epochs[grp.position].firstSat;
    we.excluded[k * kSlots + bad.slot] |= t == 0 ? kExcludedPhase : kExcludedCode;
    ++(t == 0 ? report_.excludedPhase : report_.excludedCode);
  }
  // Factor of position p *= pooled sum s / sum m over [p - W, p + W] of the window (whitened with
  // the current factor: a fixed-point iteration), clamped as the global graph's.
  const std::size_t W = std::size_t(std::max(0, options_.reweightHalfWindow_epochs));
  for (int t = 0; t < 2; ++t) {
    double* S = sumS_.data() + std::size_t(t) * (n + 1);
    double* M = sumM_.data() + std::size_t(t) * (n + 1);
    std::partial_sum(S, S + n + 1, S);
    std::partial_sum(M, M + n + 1, M);
    for (std::size_t p = 0; p < n; ++p) {
      if (!reweightedAt(p)) continue;
      const std::size_t lo = p >= W ? p - W : 0, hi = std::min(n, p + W + 1);
      const double dm = M[hi] - M[lo];
      if (dm < 3) continue;
      const double ratio = (S[hi] - S[lo]) / dm;
      float& factor = t == 0 ? at(p).phaseFactor : at(p).codeFactor;  // the ratio scales either factor
      const double floor = t == 0 ? 1.0 : std::min(1.0, options_.minCodeVarianceFactor);
      factor = float(std::clamp(double(factor) * ratio, floor, options_.maxVarianceFactor));
    }
  }
}

double OutputCorrelation::leave(gnss::GpsTime time, const CorrelationSums& own) {
  while (!left_.empty() && left_.front().time < time - halfWindow_s_) left_.pop_front();
  CorrelationSums pooled = own;
  for (const Left& l : left_) pooled += l.sums;
  left_.push_back({time, own});
  return pooled.factor();
}

double SlidingWindowSolver::oldestCorrelationFactor(const GssmGraph& g) {
  if (options_.correlationTime_s <= 0) return 1.0;
  // The oldest epoch's residuals in this, its last, solve and their pairs with the later epochs'
  // in it (whitened with this solve's weights: the epochs from earlyReweightPosition() on have not
  // had a reweighting pass yet; doc/design.md "gss-window": why their own sums are not pooled).
  windowTimes_s_.resize(count_);
  for (std::size_t p = 0; p < count_; ++p) windowTimes_s_[p] = at(p).time - at(0).time;
  steps_.collect(g, active_.size() + 1);
  const std::vector<CorrelationSums> sums = correlationSums(steps_.whitened(g), windowTimes_s_, options_.correlationTime_s);
  return correlation_.leave(at(0).time, sums.at(0));
}

void SlidingWindowSolver::emitOldest(Window& w) {
  const auto t0 = Clock::now();
  const GssmGraph& g = *w.graph;
  const Eigen::Matrix3d marginal = w.marginalsAtSolution().covariance(*g.positions[0]);
  // Q=1 as the global solver's output(): phase DDs between held arcs to >= minFixedDds satellites,
  // >= minFixedDdFraction of the epoch's phase DDs, at least one validated arc, 3-D sigma small.
  int fixedDds = 0, phaseDds = 0;
  float ratio = 1e9f;
  std::vector<gnss::SatId> sats, fixedSats;
  auto roleOf = [&](uint32_t local) { return active_[local - 1].role; };
  for (const GssmGroup& grp : g.groups) {
    if (grp.position != 0 || grp.type != GssmGroup::Phase) continue;
    // Float-only systems (GLONASS without rtk.glonass_ar) count neither as fixed nor as phase DDs.
    const bool countsForQ1 = arEligibleSystem(rtkOptions_, gnss::GnssSystem(grp.system));
    const GssmMember& ref = g.members[grp.firstMember];
    for (std::size_t i = 0; i < grp.numMembers; ++i) {
      const GssmMember& m = g.members[grp.firstMember + i];
      const gnss::SatId sat = local_.sats[m.storeSat].sat;
      if (std::find(sats.begin(), sats.end(), sat) == sats.end()) sats.push_back(sat);
      if (i == 0 || !countsForQ1) continue;
      ++phaseDds;
      if (!held(roleOf(m.arcId)) || !held(roleOf(ref.arcId))) continue;
      ++fixedDds;
      if (std::find(fixedSats.begin(), fixedSats.end(), sat) == fixedSats.end()) fixedSats.push_back(sat);
      for (uint32_t a : {m.arcId, ref.arcId})
        if (roleOf(a) == ArcRole::Fixed) ratio = std::min(ratio, active_[a - 1].fixRatio);
    }
  }
  if (!g.positions[0]->value().allFinite() || !marginal.allFinite()) {
    // A diverged window (never seen): no output for this epoch rather than a non-finite one.
    ++report_.nonFinite;
    for (std::size_t i = 0; i < count_; ++i)
      if (!at(i).position_m.allFinite()) at(i).position_m = at(i).filterPosition_m;
    return;
  }
  // Scaled for time-correlated phase errors (the Q=1 sigma test sees it), as the global output().
  const Eigen::Matrix3d cov = marginal * oldestCorrelationFactor(g);
  rtk::CombinedEpoch c;
  c.time = at(0).time;
  c.position_m = g.positions[0]->value();
  c.covariance_m2 = cov;
  c.numSats = int(sats.size());
  const bool fixedBeforeResidualTest = meetsFixedLabelRules(options_, options_.windowMaxFixedPositionSigma_m, fixedSats.size(), fixedDds, phaseDds, ratio, cov);
  // The fixed DDs' residuals only for an epoch the other rules label fixed; the session's level
  // from the epochs emitted so far (this one included), as the global output().
  FixedDdResiduals fixedResiduals;
  if (fixedBeforeResidualTest && residualTest_.enabled()) {
    for (const GssmGroup& grp : g.groups) {
      if (grp.position != 0 || grp.type != GssmGroup::Phase || !arEligibleSystem(rtkOptions_, gnss::GnssSystem(grp.system)))
        continue;
      const uint32_t refArc = g.members[grp.firstMember].arcId;
      fixedResiduals.add(g, grp, [&](std::size_t k) {
        return held(roleOf(g.members[grp.firstMember + k].arcId)) && held(roleOf(refArc));
      }, residualScratch_);
    }
    residualTest_.observe(fixedResiduals);
  }
  const bool fixed = fixedBeforeResidualTest && residualTest_.passes(fixedResiduals);
  report_.residualTestFloats += fixedBeforeResidualTest && !fixed;
  c.status = fixed ? rtk::EpochStatus::Fixed : rtk::EpochStatus::Float;
  c.ratio = fixed ? ratio : 0.0f;
  report_.fixedEpochs += fixed;
  ++report_.epochsOut;
  report_.output_s += secondsSince(t0);
  if (sink_) sink_(c);
  if (statusSink_) emitOldestStatus(g, c);
}

void SlidingWindowSolver::emitOldestStatus(const GssmGraph& g, const rtk::CombinedEpoch& c) {
  status_.epoch = c;
  status_.storeEpoch = at(0).storeEpoch;
  std::size_t group = 0;  // position 0's groups come first
  statusFiller_.fill(g, state_, local_, 0, group, status_);
  for (GssmSdStatus& sd : status_.sds) {
    // The window's arc index -> the session's arc (a split segment: the record's own arc).
    if (sd.arc == 0 || sd.arc > active_.size()) continue;
    const uint32_t id = active_[sd.arc - 1].id;
    sd.arc = (id & kSplitArcBit) ? local_.sats[sd.storeSat].slot[sd.slot].arcId : id;
  }
  statusSink_(status_);
}

void SlidingWindowSolver::marginaliseOldest(Window& w) {
  const auto t0 = Clock::now();
  GssmGraph& g = *w.graph;
  const uint32_t e0 = at(0).storeEpoch;
  // Leaving: the oldest position and the free arcs whose last epoch has passed.
  std::vector<const Vertex*> leaving{g.positions[0]};
  std::vector<const Vertex*> endedArcs;
  for (std::size_t i = 0; i < active_.size(); ++i)
    if (endedBy(active_[i].id, e0) && g.ambiguities[i + 1] && !g.ambiguities[i + 1]->fixed())
      endedArcs.push_back(g.ambiguities[i + 1]);
  // Every edge touching them, and the previous prior (merged into the new one).
  std::vector<Edge*> edges;
  std::vector<char> touchedArc(endedArcs.size(), 0);
  for (const std::unique_ptr<Edge>& e : g.graph.edges()) {
    bool touches = e.get() == w.prior;
    for (const Vertex* v : e->vertices()) {
      if (v == leaving.front()) touches = true;
      const auto it = std::find(endedArcs.begin(), endedArcs.end(), v);
      if (it != endedArcs.end()) {
        touches = true;
        touchedArc[std::size_t(it - endedArcs.begin())] = 1;
      }
    }
    if (touches) edges.push_back(e.get());
  }
  for (std::size_t k = 0; k < endedArcs.size(); ++k)
    if (touchedArc[k]) leaving.push_back(endedArcs[k]);
  const DensePrior prior = marginalizeVertices(edges, leaving);
  // Keys of the kept unknowns (no vertex survives the rebuild).
  priorKeys_.clear();
  for (const Vertex* v : prior.vertices) {
    PriorKey k;
    const auto pit = std::find(g.positions.begin(), g.positions.end(), v);
    if (pit != g.positions.end()) {
      k.position = true;
      k.key = at(std::size_t(pit - g.positions.begin())).sequence;
    } else {
      const auto ait = std::find(g.ambiguities.begin(), g.ambiguities.end(), v);
      if (ait == g.ambiguities.end()) throw std::logic_error("SlidingWindowSolver: a prior unknown is neither position nor arc");
      k.key = active_[std::size_t(ait - g.ambiguities.begin()) - 1].id;
    }
    priorKeys_.push_back(k);
  }
  priorH_ = prior.information;
  priorB_ = prior.informationVector;
  priorX0_ = prior.linearizationPoint;
  report_.maxPriorDimension = std::max(report_.maxPriorDimension, std::size_t(priorX0_.size()));
  ++report_.marginalisations;
  w.reset();  // the graph's vertices die with it
  // Slide: drop the oldest epoch and the ended arcs, then re-hold lattices that lost their gauge.
  head_ = (head_ + 1) % ring_.size();
  --count_;
  active_.erase(std::remove_if(active_.begin(), active_.end(), [&](const ActiveArc& a) { return endedBy(a.id, e0); }),
                active_.end());
  // Segments of split arcs that have left: their records are all older than the window.
  segments_.erase(std::remove_if(segments_.begin(), segments_.end(), [&](const ArcSegment& s) { return !findArc(s.id); }),
                  segments_.end());
  for (ActiveArc& a : active_) a.inPrior = false;
  for (const PriorKey& k : priorKeys_)
    if (!k.position)
      if (ActiveArc* a = findArc(uint32_t(k.key))) a->inPrior = true;
  // Lattices without arcs are gone; one that lost its held arcs is re-held at the next build.
  lattices_.erase(std::remove_if(lattices_.begin(), lattices_.end(),
                                 [&](const Lattice& l) {
                                   return std::none_of(active_.begin(), active_.end(),
                                                       [&](const ActiveArc& a) { return a.lattice == l.id; });
                                 }),
                  lattices_.end());
  report_.marginalise_s += secondsSince(t0);
}

void SlidingWindowSolver::slide() {
  if (count_ == 0) return;
  Window w;
  solveWindow(w);
  for (int pass = 0; pass < options_.maxSplitPasses && splitArcs(w) > 0; ++pass) solveWindow(w);
  if (options_.ambiguityResolution) {
    const auto t0 = Clock::now();
    const std::size_t fixedNow = resolveAmbiguities(w);
    report_.ar_s += secondsSince(t0);
    if (fixedNow > 0) solveWindow(w);
  }
  emitOldest(w);
  if (options_.reweightPasses > 0) reweight(w);
  marginaliseOldest(w);
}

std::vector<rtk::CombinedEpoch> SlidingWindowSolver::solve(const rtk::RtkOptions& rtkOptions, const GssmOptions& options,
                                                           const rtk::MeasurementStore& store,
                                                           const rtk::FilterTrajectory& forward,
                                                           const std::vector<rtk::ArcInfo>& arcs, int windowEpochs,
                                                           WindowReport* report) {
  // Start values of the arcs: the forward pass's most converged SD bias of each (as the global graph).
  rtk::ArcStartValues init;
  for (const rtk::BiasRecord& b : forward.biases)
    if (b.arcId <= arcs.size()) init.offer(b);
  std::vector<rtk::CombinedEpoch> out;
  out.reserve(forward.epochs.size());
  SlidingWindowSolver w(rtkOptions, options, store, arcs, windowEpochs, std::move(init),
                        [&](const rtk::CombinedEpoch& c) { out.push_back(c); });
  for (std::size_t i = 0; i < forward.epochs.size(); ++i) w.addEpoch(forward, i);
  w.finish();
  if (report) *report = w.report();
  return out;
}

}  // namespace gss::graph
