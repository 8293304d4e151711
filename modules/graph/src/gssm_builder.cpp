#include "gss/graph/gssm_builder.h"

#include "arc_union.h"
#include "flag_runs.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/geodesy.h"
#include "gss/rtk/sd_measurement.h"

namespace gss::graph {

namespace {
/** A satellite of store epoch e has a rover Doppler (the filter's velocity is measured there). */
bool epochHasRoverDoppler(const rtk::MeasurementStore& store, std::size_t e) {
  for (const rtk::SatelliteRecord* s = store.begin(e); s != store.end(e); ++s)
    if (s->slot[0].roverDoppler_Hz != 0) return true;
  return false;
}
}  // namespace


namespace {


/** The runs [a, b] of positions 0..n-1 without a phase DD group and with fewer than minCodeDds code
 *  DDs (per system the most of any frequency: further frequencies add no geometry). */
std::vector<std::pair<std::size_t, std::size_t>> unmeasuredRuns(const GssmGraph& g, std::size_t n, int minCodeDds) {
  std::vector<char> measured(n, 0);
  std::vector<uint16_t> codeDds(n * gnss::kNumSystems, 0);  // [position][system]
  for (const GssmGroup& grp : g.groups) {
    if (grp.type == GssmGroup::Phase) measured[grp.position] = 1;
    if (grp.type != GssmGroup::Code) continue;
    uint16_t& c = codeDds[std::size_t(grp.position) * gnss::kNumSystems + grp.system];
    c = std::max(c, uint16_t(grp.numMembers - 1));
  }
  for (std::size_t p = 0; p < n; ++p) {
    int dds = 0;
    for (int sys = 0; sys < gnss::kNumSystems; ++sys) dds += codeDds[p * gnss::kNumSystems + std::size_t(sys)];
    if (dds > 0 && dds >= minCodeDds) measured[p] = 1;
  }
  return flagRuns(measured, false);
}

/** The filter's SD residual of satellite record s, slot f, evaluated at the base (the DD groups'
 *  and the inter-system edges' measurement): lambda Phi_r - (rho(s, b) - c dts + T) + ... */
rtk::SdResidual sdAtBase(const rtk::SatelliteRecord& s, int f, const Eigen::Vector3d& base) {
  return rtk::sdResidual(s, f, rtk::roverModel_m(s, gnss::geometricRangeSagnac_m(s.satPos_m, base)));
}

/** The exclusion bits that keep an SD out of a group of that type (withFilterRejections: the
 *  filter's gate rejections alone do not). */
uint8_t memberExclusionBits(bool phase, bool withFilterRejections) {
  return phase ? (withFilterRejections ? kExcludedPhase : kExcludedPhase | kPhaseRejectedByFilter)
               : (withFilterRejections ? kExcludedCode : kExcludedCode | kCodeRejectedByFilter);
}

/** The members an edge was built from are those of now (same SDs, arcs and sigmas): it stays. */
bool sameMembers(const std::vector<GssmMember>& now, const GssmMember* old, std::size_t numOld) {
  if (now.size() != numOld) return false;
  for (std::size_t i = 0; i < numOld; ++i)
    if (now[i].storeSat != old[i].storeSat || now[i].arcId != old[i].arcId || now[i].sigma_m != old[i].sigma_m)
      return false;
  return true;
}

}  // namespace

GssmBuilder::GssmBuilder(const rtk::RtkOptions& rtkOptions, const GssmOptions& options,
                         const rtk::MeasurementStore& store)
    : rtkOptions_(rtkOptions), options_(options), store_(store) {
  static_assert(rtk::kMaxFreqSlots <= 8, "GssmMember keeps the slot in 3 bits");
  rtkOptions_.cn0DeficitWeight = options_.cn0DeficitWeight;  // the graph's own share of the C/N0 model
}

void groupResidualsWithoutCommonMode(const Eigen::VectorXd& r, const GssmMember* members, std::vector<double>& v_m,
                                     const std::vector<char>* commonModeOf) {
  const int m = int(r.size());
  v_m.assign(std::size_t(m + 1), 0.0);
  double sw = 0, swv = 0;
  for (int i = 0; i <= m; ++i) {
    v_m[std::size_t(i)] = i == 0 ? 0.0 : -r(i - 1);
    if (commonModeOf && !(*commonModeOf)[std::size_t(i)]) continue;
    const double w = 1.0 / (members[i].sigma_m * members[i].sigma_m);
    sw += w;
    swv += w * v_m[std::size_t(i)];
  }
  const double c = swv / sw;
  for (int i = 0; i <= m; ++i) v_m[std::size_t(i)] -= c;
}

void groupPostfitResiduals(const Eigen::VectorXd& r, const GssmMember* members, std::vector<double>& u,
                           const std::vector<char>* commonModeOf) {
  groupResidualsWithoutCommonMode(r, members, u, commonModeOf);
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = std::fabs(u[i]) / members[i].sigma_m;
}

std::size_t GssmBuilder::readmitFilterRejections(GssmState& st, const GssmGraph& g, double maxNormalised) const {
  EdgeScratch scratch;
  Eigen::VectorXd r;
  std::vector<double> u;
  std::vector<char> accepted;  // the common mode from the members not rejected (a bad candidate would shift it)
  std::size_t readmitted = 0;
  for (std::size_t p = 0; p < st.storeEpochs.size(); ++p) {
    const std::size_t e = st.storeEpochs[p];
    bool anyRejected = false;
    for (const rtk::SatelliteRecord* s = store_.begin(e); s != store_.end(e) && !anyRejected; ++s)
      for (int f = 0; f < store_.numFrequencies; ++f)
        anyRejected = anyRejected || (st.excluded[st.excludedIndex(std::size_t(s - store_.sats.data()), f)] &
                                      (kPhaseRejectedByFilter | kCodeRejectedByFilter));
    if (!anyRejected) continue;
    for (int sys = 0; sys < gnss::kNumSystems; ++sys) {
      if (!graphUsesSystem(rtkOptions_, gnss::GnssSystem(sys))) continue;
      for (int f = 0; f < store_.numFrequencies; ++f)
        for (const bool phase : {true, false}) {
          const uint8_t bit = phase ? kPhaseRejectedByFilter : kCodeRejectedByFilter;
          groupMembers(st, p, gnss::GnssSystem(sys), f, phase, scratch.members, true);
          if (phase)  // an arc without a vertex (all of it rejected) cannot be evaluated
            scratch.members.erase(std::remove_if(scratch.members.begin(), scratch.members.end(),
                                                 [&](const GssmMember& m) { return g.ambiguities[m.arcId] == nullptr; }),
                                  scratch.members.end());
          accepted.assign(scratch.members.size(), 0);
          int numAccepted = 0;
          for (std::size_t i = 0; i < scratch.members.size(); ++i) {
            accepted[i] = !(st.excluded[st.excludedIndex(scratch.members[i].storeSat, int(scratch.members[i].slot))] & bit);
            numAccepted += accepted[i];
          }
          if (numAccepted == int(scratch.members.size()) || numAccepted < 2) continue;  // no candidate, or no common mode
          const std::unique_ptr<Edge> edge = makeGroupEdge(g, p, f, phase, scratch);
          if (!edge) continue;
          r.resize(int(scratch.members.size()) - 1);
          edge->evaluateError(r, nullptr);
          groupPostfitResiduals(r, scratch.members.data(), u, &accepted);
          for (std::size_t i = 0; i < scratch.members.size(); ++i) {
            uint8_t& x = st.excluded[st.excludedIndex(scratch.members[i].storeSat, int(scratch.members[i].slot))];
            if ((x & bit) && u[i] <= maxNormalised) {
              x &= uint8_t(~bit);
              ++readmitted;
            }
          }
        }
    }
  }
  return readmitted;
}

bool graphUsesSystem(const rtk::RtkOptions& rtkOptions, gnss::GnssSystem sys) {
  return (rtkOptions.systems & gnss::systemBit(sys)) != 0;
}

bool arEligibleSystem(const rtk::RtkOptions& rtkOptions, gnss::GnssSystem sys) {
  return graphUsesSystem(rtkOptions, sys) && (sys != gnss::GnssSystem::GLONASS || rtkOptions.glonassAr);
}

GssmState GssmBuilder::initialState(const rtk::FilterTrajectory& forward, const std::vector<rtk::ArcInfo>& arcs) const {
  if (store_.sats.size() > GssmMember::kMaxStoreSat)
    throw std::length_error("GssmBuilder: more satellite records than GssmMember indexes (2^29)");
  GssmState st;
  for (const rtk::TrajectoryEpoch& te : forward.epochs) {
    if (te.status == rtk::EpochStatus::None || te.storeEpoch >= store_.size()) continue;
    st.storeEpochs.push_back(te.storeEpoch);
    st.times.push_back(store_.epoch(te.storeEpoch).solutionTime);
    st.positions_m.push_back(te.bestPosition());
    st.filterPositions_m.push_back(te.bestPosition());
  }
  const std::size_t n = st.storeEpochs.size();
  st.phaseFactor.assign(n, 1.0f);
  st.codeFactor.assign(n, 1.0f);
  st.dopplerFactor.assign(n, 1.0f);
  st.motionFactorH.assign(n, 1.0f);
  st.motionFactorV.assign(n, 1.0f);
  const std::size_t numArcs = arcs.size() + 1;
  st.ambiguity_cyc.assign(numArcs, std::numeric_limits<double>::quiet_NaN());
  st.role.assign(numArcs, ArcRole::Unused);
  st.anchor.assign(numArcs, 0);
  st.fixRatio.assign(numArcs, 0.0f);
  st.arcEpochs.assign(numArcs, 0);
  st.clusterParent.resize(numArcs);
  std::iota(st.clusterParent.begin(), st.clusterParent.end(), 0u);
  st.clusterOffset_cyc.assign(numArcs, 0);
  std::size_t endRecord = 0;
  if (n > 0) {
    st.firstRecord = store_.epoch(st.storeEpochs.front()).firstSat;
    endRecord = std::size_t(store_.end(st.storeEpochs.back()) - store_.sats.data());
  }
  st.excluded.assign((endRecord - st.firstRecord) * rtk::kMaxFreqSlots, 0);
  st.arcOf.assign(st.excluded.size(), 0);
  for (std::size_t k = st.firstRecord; k < endRecord; ++k)
    for (int f = 0; f < rtk::kMaxFreqSlots; ++f) st.arcOf[st.excludedIndex(k, f)] = store_.sats[k].slot[f].arcId;
  // The filter's innovation gate (against its predicted state) screens NLOS phase and code
  // outliers: the SDs of the DDs it rejected start excluded.
  if (options_.useFilterRejections)
    for (const rtk::TrajectoryEpoch& te : forward.epochs) {
      if (n == 0 || te.storeEpoch < st.storeEpochs.front() || te.storeEpoch > st.storeEpochs.back()) continue;
      if (!filterRejectionsCredible(te, forward, store_, options_.filterRejectionMaxFraction)) continue;
      for (uint32_t k = te.firstDd; k < te.firstDd + te.numDd && k < forward.dds.size(); ++k) {
        const rtk::DdRecord& d = forward.dds[k];
        if (!d.rejected || d.doppler) continue;
        for (const rtk::SatelliteRecord* s = store_.begin(te.storeEpoch); s != store_.end(te.storeEpoch); ++s)
          if (s->sat == d.sat)
            st.excluded[st.excludedIndex(std::size_t(s - store_.sats.data()), d.slot)] |= d.phase ? kPhaseRejectedByFilter
                                                                                               : kCodeRejectedByFilter;
      }
    }
  // The filter's most converged SD bias of each arc (same parameterisation: rover - base, cycles).
  std::vector<float> bestStd(numArcs, std::numeric_limits<float>::infinity());
  for (const rtk::BiasRecord& b : forward.biases) {
    if (b.arcId == 0 || b.arcId >= numArcs || !(b.std_cyc < bestStd[b.arcId])) continue;
    bestStd[b.arcId] = b.std_cyc;
    st.ambiguity_cyc[b.arcId] = b.value_cyc;
  }
  // Arcs the filter never estimated: Phi_sd - P_sd / lambda at their first epoch.
  for (std::size_t p = 0; p < n; ++p) {
    const std::size_t e = st.storeEpochs[p];
    for (const rtk::SatelliteRecord* s = store_.begin(e); s != store_.end(e); ++s)
      for (int f = 0; f < store_.numFrequencies; ++f) {
        const rtk::SlotObservation& o = s->slot[f];
        if (o.arcId == 0 || o.arcId >= numArcs || !o.hasPhase() || !o.hasCode()) continue;
        if (std::isnan(st.ambiguity_cyc[o.arcId])) st.ambiguity_cyc[o.arcId] = rtk::sdInitialBias_cyc(*s, f);
      }
  }
  return st;
}

double GssmBuilder::codePhaseRatioAt(const GssmState& state, std::size_t position) const {
  // Without Doppler the code is all that holds the trajectory between phase arcs.
  // With many satellites a biased pseudorange stands out in the residuals (reweighting, post-fit
  // test), so code may carry its real weight; with few it cannot be seen and stays de-weighted.
  const std::size_t e = state.storeEpochs[position];
  int withCode = 0;
  for (const rtk::SatelliteRecord* s = store_.begin(e); s != store_.end(e); ++s) withCode += s->slot[0].hasCode();
  if (options_.codeRedundantMinSatellites > 0 && withCode >= options_.codeRedundantMinSatellites)
    return options_.codePhaseRatioRedundant;
  return epochHasRoverDoppler(store_, e) ? options_.codePhaseRatio : options_.codePhaseRatioWithoutDoppler;
}

bool GssmBuilder::isGroupMember(const GssmState& state, std::size_t record, int slot, uint8_t excludedBits) const {
  const rtk::SlotObservation& o = store_.sats[record].slot[slot];
  const uint32_t arc = state.arcOf[state.excludedIndex(record, slot)];
  if (!o.hasPhase() || !o.hasCode() || arc == 0 || arc >= state.numArcs()) return false;
  return (state.excluded[state.excludedIndex(record, slot)] & excludedBits) == 0;
}

void GssmBuilder::groupMembers(const GssmState& state, std::size_t position, gnss::GnssSystem sys, int slot,
                               bool phase, std::vector<GssmMember>& out, bool withFilterRejections) const {
  out.clear();
  const uint8_t excludedBits = memberExclusionBits(phase, withFilterRejections);
  const std::size_t e = state.storeEpochs[position];
  const rtk::SatelliteRecord* first = store_.begin(e);
  float bestEl = -10.0f;
  const double codeRatio = phase ? 1.0 : codePhaseRatioAt(state, position);
  for (const rtk::SatelliteRecord* s = first; s != store_.end(e); ++s) {
    if (s->sat.sys != sys) continue;
    const std::size_t k = std::size_t(s - store_.sats.data());
    if (!isGroupMember(state, k, slot, excludedBits)) continue;
    GssmMember m;
    m.storeSat = uint32_t(k);
    m.slot = uint8_t(slot);
    m.arcId = state.arcOf[state.excludedIndex(k, slot)];
    const double factor = phase ? state.phaseFactor[position] : state.codeFactor[position];
    const double ratio = phase ? 1.0 : codeRatio;
    m.sigma_m = ratio * std::sqrt(rtk::sdPhaseVariance_m2(rtkOptions_, *s) * factor);
    out.push_back(m);
    if (s->el_rad > bestEl) {  // reference first: the highest satellite
      bestEl = s->el_rad;
      std::swap(out.front(), out.back());
    }
  }
}

std::size_t GssmBuilder::updateGauge(GssmState& st) const {
  const std::size_t numArcs = st.numArcs();
  ArcUnion uf(numArcs);
  std::vector<char> used(numArcs, 0);
  std::fill(st.arcEpochs.begin(), st.arcEpochs.end(), 0u);
  std::vector<GssmMember> members;
  for (std::size_t p = 0; p < st.storeEpochs.size(); ++p)
    for (int sys = 0; sys < gnss::kNumSystems; ++sys) {
      if (!graphUsesSystem(rtkOptions_, gnss::GnssSystem(sys))) continue;
      for (int f = 0; f < store_.numFrequencies; ++f) {
        groupMembers(st, p, gnss::GnssSystem(sys), f, true, members);
        if (members.size() < 2) continue;
        for (const GssmMember& m : members) {
          used[m.arcId] = 1;
          ++st.arcEpochs[m.arcId];
          uf.join(m.arcId, members.front().arcId);
        }
      }
    }
  // Inter-system edges: a system's lone satellite measures there (its arc its own component
  // unless a group joins it elsewhere; the edge's bias absorbs the gauge).
  if (options_.interSystemPhase != InterSystemPairs::Off || options_.interSystemWithoutDds != InterSystemPairs::Off) {
    EdgeScratch scratch;
    for (std::size_t p = 0; p < st.storeEpochs.size(); ++p)
      for (int f = 0; f < store_.numFrequencies; ++f) {
        crossSystemMembers(st, p, f, true, scratch, members);
        for (const GssmMember& m : members) used[m.arcId] = 1;
      }
  }
  // Per component: a held arc (pivot or fixed) if any, else the longest arc becomes the pivot.
  std::vector<uint32_t> held(numArcs, 0), longest(numArcs, 0);
  for (uint32_t a = 1; a < numArcs; ++a) {
    if (!used[a]) {
      st.role[a] = ArcRole::Unused;
      continue;
    }
    if (st.role[a] == ArcRole::Unused) st.role[a] = ArcRole::Free;
    const uint32_t c = uf.find(a);
    if ((st.role[a] == ArcRole::Pivot || st.role[a] == ArcRole::Fixed) &&
        (held[c] == 0 || st.role[a] == ArcRole::Pivot))
      held[c] = a;
    if (longest[c] == 0 || st.arcEpochs[a] > st.arcEpochs[longest[c]]) longest[c] = a;
  }
  std::size_t components = 0;
  for (uint32_t a = 1; a < numArcs; ++a) {
    if (!used[a]) continue;
    const uint32_t c = uf.find(a);
    if (c == a) ++components;
    if (held[c] == 0) {
      held[c] = longest[c];
      st.role[longest[c]] = ArcRole::Pivot;
    }
  }
  for (uint32_t a = 1; a < numArcs; ++a) st.anchor[a] = used[a] ? held[uf.find(a)] : 0;
  return components;
}

void GssmBuilder::build(const GssmState& st, GssmGraph& g) const {
  const std::size_t n = st.storeEpochs.size();
  g.positions.assign(n, nullptr);
  g.ambiguities.assign(st.numArcs(), nullptr);
  g.groups.clear();
  g.members.clear();
  g.motion.clear();
  g.motionEdges = 0;
  g.dopplerEdges = 0;
  g.crossEdges.clear();
  g.crossMembers.clear();
  g.interSystemBiases.clear();
  // Upper bounds: per position a prior, a Doppler and a motion edge and per (system, slot) two
  // groups; per satellite record and slot a phase and a code member, plus a Doppler member.
  std::size_t sats = 0;
  for (std::size_t p = 0; p < n; ++p) sats += std::size_t(store_.end(st.storeEpochs[p]) - store_.begin(st.storeEpochs[p]));
  std::size_t systems = 0;
  for (int sys = 0; sys < gnss::kNumSystems; ++sys) systems += graphUsesSystem(rtkOptions_, gnss::GnssSystem(sys));
  const std::size_t groupsPerPosition = 2 * systems * std::size_t(std::max(store_.numFrequencies, 1));
  const std::size_t slots = std::size_t(std::max(store_.numFrequencies, 1));
  g.graph.reserve(n + st.numArcs(), n * (3 + groupsPerPosition));
  g.groups.reserve(n * (1 + groupsPerPosition));
  g.members.reserve(sats * (2 * slots + 1));
  g.motion.reserve(n);
  for (std::size_t p = 0; p < n; ++p) g.positions[p] = g.graph.addVertex<PositionVertex>(st.positions_m[p]);
  for (std::size_t a = 1; a < st.numArcs(); ++a) {
    if (st.role[a] == ArcRole::Unused) continue;
    g.ambiguities[a] = g.graph.addVertex<AmbiguityVertex>(st.ambiguity_cyc[a]);
    g.ambiguities[a]->setFixed(st.role[a] != ArcRole::Free);
  }
  // Free arcs of an integer cluster (not held): tied to their cluster root by its integer difference.
  for (std::size_t a = 1; a < st.numArcs() && a < st.clusterParent.size(); ++a) {
    int64_t offset = 0;
    const uint32_t root = st.clusterRoot(uint32_t(a), offset);
    if (root == a || !g.ambiguities[a] || !g.ambiguities[root] || st.role[a] != ArcRole::Free || st.role[root] != ArcRole::Free)
      continue;
    g.graph.addEdge<AmbiguityCombinationEdge>(std::vector<AmbiguityVertex*>{g.ambiguities[a], g.ambiguities[root]},
                                              std::vector<double>{1.0, -1.0}, double(offset), options_.integerConstraintSigma_cyc);
  }
  std::vector<AmbiguityVertex*> comboVertices;
  std::vector<double> comboCoefficients;
  for (const GssmState::IntegerCombination& c : st.combinations) {
    comboVertices.clear();
    comboCoefficients.clear();
    bool anyFree = false;
    for (uint32_t k = c.first; k < c.first + c.size; ++k) {
      AmbiguityVertex* v = g.ambiguities[st.combinationArcs[k]];
      if (!v) break;
      anyFree = anyFree || st.role[st.combinationArcs[k]] == ArcRole::Free;
      comboVertices.push_back(v);
      comboCoefficients.push_back(double(st.combinationCoefficients[k]));
    }
    if (comboVertices.size() != c.size || !anyFree) continue;
    g.graph.addEdge<AmbiguityCombinationEdge>(comboVertices, comboCoefficients, c.value_cyc, options_.integerConstraintSigma_cyc);
  }
  const std::size_t firstPrior = g.graph.edges().size();
  if (options_.positionPriorSigma_m > 0)
    for (std::size_t p = 0; p < n; ++p)
      g.graph.addEdge<PositionPriorEdge>(g.positions[p], st.filterPositions_m[p],
                                         NoiseModel::isotropic(3, options_.positionPriorSigma_m));

  EdgeScratch scratch;
  for (std::size_t p = 0; p < n; ++p)
    for (int sys = 0; sys < gnss::kNumSystems; ++sys) {
      if (!graphUsesSystem(rtkOptions_, gnss::GnssSystem(sys))) continue;
      for (int f = 0; f < store_.numFrequencies; ++f)
        for (int type = 0; type < 2; ++type) {
          const bool phase = type == 0;
          groupMembers(st, p, gnss::GnssSystem(sys), f, phase, scratch.members);
          std::unique_ptr<Edge> edge = makeGroupEdge(g, p, f, phase, scratch);
          if (!edge) continue;
          GssmGroup grp;
          grp.position = uint32_t(p);
          grp.phase = phase;
          grp.type = phase ? GssmGroup::Phase : GssmGroup::Code;
          grp.system = uint8_t(sys);
          grp.slot = uint8_t(f);
          grp.firstMember = uint32_t(g.members.size());
          grp.numMembers = uint16_t(scratch.members.size());
          grp.edgeIndex = uint32_t(g.graph.edges().size());
          grp.edge = g.graph.addEdge(std::move(edge));
          g.members.insert(g.members.end(), scratch.members.begin(), scratch.members.end());
          g.groups.push_back(grp);
        }
    }

  if (options_.interSystemPhase != InterSystemPairs::Off || options_.interSystemCode != InterSystemPairs::Off ||
      options_.interSystemWithoutDds != InterSystemPairs::Off) {
    std::vector<GssmMember> members;
    for (std::size_t p = 0; p < n; ++p)
      for (int f = 0; f < store_.numFrequencies; ++f)
        for (int type = 0; type < 2; ++type) {
          const bool phase = type == 0;
          crossSystemMembers(st, p, f, phase, scratch, members);
          std::unique_ptr<Edge> edge = makeCrossEdge(st, g, p, f, phase, members, scratch, true);
          if (!edge) continue;
          GssmCrossEdge ce;
          ce.position = uint32_t(p);
          ce.slot = uint8_t(f);
          ce.phase = phase;
          ce.firstMember = uint32_t(g.crossMembers.size());
          ce.numMembers = uint16_t(members.size());
          ce.edgeIndex = uint32_t(g.graph.edges().size());
          g.graph.addEdge(std::move(edge));
          g.crossMembers.insert(g.crossMembers.end(), members.begin(), members.end());
          g.crossEdges.push_back(ce);
        }
  }

  // Runs of positions without a DD (the groups are complete here). Moving gaps: their priors
  // weakened in place (the edge order, and so every other run's bits, unchanged).
  if (options_.positionPriorSigma_m > 0 && options_.movingGapMin_s > 0) {
    const std::vector<char> gap = movingGapPositions(st, unmeasuredRuns(g, n, 1));
    for (std::size_t p = 0; p < n; ++p) {
      if (!gap[p]) continue;
      // Position p's prior is edge firstPrior + p (the prior loop above adds one per position).
      const Edge& old = *g.graph.edges()[firstPrior + p];
      if (old.vertices().size() != 1 || old.vertices()[0] != g.positions[p])
        throw std::logic_error("GssmBuilder::build: the position priors are not where the moving-gap rule expects them");
      g.graph.replaceEdge(firstPrior + p, std::make_unique<PositionPriorEdge>(
                                                g.positions[p], st.filterPositions_m[p],
                                                NoiseModel::isotropic(3, options_.movingGapPriorSigma_m)));
    }
  }

  for (std::size_t p = 1; p < n; ++p) {
    std::unique_ptr<Edge> edge = makeDopplerEdge(st, g, p, scratch);
    if (!edge) continue;
    GssmGroup grp;
    grp.position = uint32_t(p);
    grp.phase = false;
    grp.type = GssmGroup::Doppler;
    grp.firstMember = uint32_t(g.members.size());
    grp.numMembers = uint16_t(scratch.members.size());
    grp.edgeIndex = uint32_t(g.graph.edges().size());
    grp.edge = g.graph.addEdge(std::move(edge));
    g.members.insert(g.members.end(), scratch.members.begin(), scratch.members.end());
    g.groups.push_back(grp);
    ++g.dopplerEdges;
  }
  for (std::size_t p = 0; p < n; ++p) {
    std::unique_ptr<Edge> edge = makeMotionEdge(st, g, p);
    if (!edge) continue;
    g.motion.push_back({uint32_t(p), uint32_t(g.graph.edges().size())});
    g.graph.addEdge(std::move(edge));
    ++g.motionEdges;
  }
  if (options_.noReverseSigma_m > 0) addNoReverseEdges(st, unmeasuredRuns(g, n, options_.noReverseMinCodeDds), g);
}

void GssmBuilder::addNoReverseEdges(const GssmState& st, const std::vector<std::pair<std::size_t, std::size_t>>& gaps,
                                    GssmGraph& g) const {
  const std::size_t n = st.positions_m.size(), reach = std::size_t(std::max(options_.noReverseReach, 1));
  for (const auto& [a, b] : gaps) {
    if (a == 0 || b + 1 >= n) continue;  // bounded by measured positions a - 1 and b + 1
    const std::size_t from = a >= reach ? a - reach : 0, to = std::min(n - 1, b + reach);
    const Eigen::Matrix3d enu = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(st.positions_m[a]));
    Eigen::Vector3d travel = enu * (st.positions_m[to] - st.positions_m[from]);
    travel.z() = 0.0;
    if (travel.norm() <= 1.0) continue;
    const Eigen::Vector3d direction = enu.transpose() * travel.normalized();
    for (std::size_t p = a; p <= b + 1; ++p)
      g.graph.addEdge<NoReverseEdge>(g.positions[p - 1], g.positions[p], direction, options_.noReverseSigma_m);
  }
}

bool GssmBuilder::refresh(const GssmState& st, GssmGraph& g, const EdgeReplacer& replace) const {
  EdgeScratch scratch;
  for (GssmGroup& grp : g.groups) {
    if (grp.type == GssmGroup::Doppler) {
      std::unique_ptr<Edge> edge = makeDopplerEdge(st, g, grp.position, scratch);
      if (!edge || scratch.members.size() > grp.numMembers) return false;
      std::copy(scratch.members.begin(), scratch.members.end(), g.members.begin() + grp.firstMember);
      grp.numMembers = uint16_t(scratch.members.size());
      grp.edge = edge.get();
      if (!replace(grp.edgeIndex, std::move(edge))) return false;
      continue;
    }
    groupMembers(st, grp.position, gnss::GnssSystem(grp.system), grp.slot, grp.phase, scratch.members);
    // Unchanged members and sigmas: the edge stays as it is (most groups of a reweighting pass).
    if (sameMembers(scratch.members, g.members.data() + grp.firstMember, grp.numMembers)) continue;
    if (scratch.members.size() > grp.numMembers) return false;  // only exclusions keep the structure
    std::unique_ptr<Edge> edge = makeGroupEdge(g, grp.position, grp.slot, grp.phase, scratch);
    if (!edge) return false;
    std::copy(scratch.members.begin(), scratch.members.end(), g.members.begin() + grp.firstMember);
    grp.numMembers = uint16_t(scratch.members.size());
    grp.edge = edge.get();
    if (!replace(grp.edgeIndex, std::move(edge))) return false;
  }
  // An epoch that exclusions leave without a DD (where interSystemWithoutDds would add an edge)
  // has lost a group above, which already sent it to a rebuild.
  std::vector<GssmMember> members;
  for (GssmCrossEdge& ce : g.crossEdges) {
    crossSystemMembers(st, ce.position, ce.slot, ce.phase, scratch, members);
    if (sameMembers(members, g.crossMembers.data() + ce.firstMember, ce.numMembers)) continue;
    if (members.size() > ce.numMembers) return false;
    std::unique_ptr<Edge> edge = makeCrossEdge(st, g, ce.position, ce.slot, ce.phase, members, scratch, false);
    if (!edge) return false;
    std::copy(members.begin(), members.end(), g.crossMembers.begin() + ce.firstMember);
    ce.numMembers = uint16_t(members.size());
    if (!replace(ce.edgeIndex, std::move(edge))) return false;
  }
  for (const GssmMotionEdge& me : g.motion) {
    std::unique_ptr<Edge> edge = makeMotionEdge(st, g, me.position);
    if (!edge || !replace(me.edgeIndex, std::move(edge))) return false;
  }
  return true;
}

void GssmBuilder::crossSystemMembers(const GssmState& st, std::size_t p, int f, bool phase, EdgeScratch& scratch,
                                     std::vector<GssmMember>& out) const {
  out.clear();
  const InterSystemPairs always = phase ? options_.interSystemPhase : options_.interSystemCode;
  const InterSystemPairs withoutDds = options_.interSystemWithoutDds;
  if (always == InterSystemPairs::Off && withoutDds == InterSystemPairs::Off) return;
  auto joins = [](InterSystemPairs pairs, gnss::GnssSystem system) {
    return pairs == InterSystemPairs::All ||
           (pairs == InterSystemPairs::GpsQzss && (system == gnss::GnssSystem::GPS || system == gnss::GnssSystem::QZSS));
  };
  // Members per system first (groupMembers' test, without its sigmas: most epochs join nothing),
  // and whether the epoch's groups have any DD.
  int count[gnss::kNumSystems] = {};
  const uint8_t bits = memberExclusionBits(phase, false);
  const std::size_t e = st.storeEpochs[p];
  for (const rtk::SatelliteRecord* s = store_.begin(e); s != store_.end(e); ++s)
    if (graphUsesSystem(rtkOptions_, s->sat.sys) && isGroupMember(st, std::size_t(s - store_.sats.data()), f, bits))
      ++count[int(s->sat.sys)];
  int dds = 0;
  for (int n : count) dds += std::max(n - 1, 0);
  // This epoch's rule: without a DD both rules' systems (the sets nest: the wider).
  const InterSystemPairs rule = dds == 0 ? std::max(always, withoutDds) : always;
  int systems = 0;
  for (int sys = 0; sys < gnss::kNumSystems; ++sys) systems += count[sys] > 0 && joins(rule, gnss::GnssSystem(sys));
  if (systems < 2) return;
  for (int sys = 0; sys < gnss::kNumSystems; ++sys) {
    if (count[sys] == 0 || !joins(rule, gnss::GnssSystem(sys))) continue;
    groupMembers(st, p, gnss::GnssSystem(sys), f, phase, scratch.systemMembers);
    out.insert(out.end(), scratch.systemMembers.begin(), scratch.systemMembers.end());
  }
}

std::unique_ptr<Edge> GssmBuilder::makeCrossEdge(const GssmState& st, GssmGraph& g, std::size_t p, int f, bool phase,
                                                 const std::vector<GssmMember>& members, EdgeScratch& scratch,
                                                 bool mayAddVertices) const {
  if (members.empty()) return nullptr;
  const Eigen::Vector3d& base = store_.basePosition_m;
  scratch.crossMembers.clear();
  scratch.others.clear();
  scratch.biases.clear();
  int system = -1;
  gnss::GnssSystem firstSys{}, lastSys{};
  uint32_t firstAnchor = 0;
  std::vector<int> newBiases;  // rows whose bias vertex this edge creates
  for (const GssmMember& m : members) {
    const rtk::SatelliteRecord& s = store_.sats[m.storeSat];
    if (phase && g.ambiguities[m.arcId] == nullptr) return nullptr;  // not after updateGauge
    if (system < 0 || s.sat.sys != lastSys) {
      ++system;
      lastSys = s.sat.sys;
      const uint32_t anchor = phase ? st.anchor[m.arcId] : 0;
      if (system == 0) {
        firstSys = s.sat.sys;
        firstAnchor = anchor;
      } else {
        const std::array<uint32_t, 5> key{uint32_t(phase), uint32_t(f), uint32_t(firstSys) * 16u + uint32_t(s.sat.sys),
                                          firstAnchor, anchor};
        auto it = g.interSystemBiases.find(key);
        if (it == g.interSystemBiases.end()) {
          if (!mayAddVertices) return nullptr;
          it = g.interSystemBiases.emplace(key, g.graph.addVertex<InterSystemBiasVertex>(0.0)).first;
          newBiases.push_back(int(scratch.biases.size()));
        }
        scratch.biases.push_back(it->second);
      }
    }
    const rtk::SdResidual y = sdAtBase(s, f, base);
    scratch.crossMembers.push_back({&s.satPos_m, (s.satPos_m - base).norm(), phase ? y.phase_m : y.code_m, m.sigma_m,
                                    s.wavelength_m(f), system});
    if (phase) scratch.others.push_back(g.ambiguities[m.arcId]);
  }
  if (scratch.biases.empty()) return nullptr;
  const double huberK = phase ? options_.phaseHuberK : options_.codeHuberK;
  const double rows = double(scratch.biases.size());
  const RobustKernel kernel = huberK > 0 ? RobustKernel::huber(std::sqrt(rows) + huberK) : RobustKernel::none();
  auto edge = std::make_unique<InterSystemDifferenceEdge>(g.positions[p], scratch.biases, scratch.others,
                                                          scratch.crossMembers, &base, kernel);
  // A new bias starts where this epoch puts it (the gauges' difference is arbitrary, often metres:
  // from 0 the robust kernel would crawl to it).
  if (!newBiases.empty()) {
    Eigen::VectorXd r(edge->residualDimension());
    edge->evaluateError(r, nullptr);
    for (int j : newBiases) scratch.biases[std::size_t(j)]->setValue(InterSystemBiasVertex::Value::Constant(-r(j)));
  }
  return edge;
}

std::unique_ptr<Edge> GssmBuilder::makeGroupEdge(const GssmGraph& g, std::size_t p, int f, bool phase,
                                                 EdgeScratch& scratch) const {
  const std::vector<GssmMember>& members = scratch.members;
  if (members.size() < 2) return nullptr;
  if (phase)
    for (const GssmMember& m : members)
      if (g.ambiguities[m.arcId] == nullptr) return nullptr;  // cannot happen after updateGauge with the same exclusions
  const Eigen::Vector3d& base = store_.basePosition_m;
  const int m = int(members.size()) - 1;
  scratch.sd_m.clear();
  scratch.ranges.clear();
  scratch.others.clear();
  Eigen::VectorXd sigmas(m + 1);
  for (int i = 0; i <= m; ++i) {
    const rtk::SatelliteRecord& s = store_.sats[members[std::size_t(i)].storeSat];
    const rtk::SdResidual y = sdAtBase(s, f, base);
    scratch.sd_m.push_back(phase ? y.phase_m : y.code_m);
    sigmas(i) = members[std::size_t(i)].sigma_m;
  }
  const rtk::SatelliteRecord& ref = store_.sats[members.front().storeSat];
  const SatelliteGeometry refGeometry{ref.satPos_m, ref.satPos_m};
  Eigen::VectorXd dd(m);
  scratch.wavelengths_m.clear();
  scratch.satellites_m.assign(1, &ref.satPos_m);
  for (int k = 1; k <= m; ++k) {
    const rtk::SatelliteRecord& s = store_.sats[members[std::size_t(k)].storeSat];
    scratch.ranges.emplace_back(refGeometry, SatelliteGeometry{s.satPos_m, s.satPos_m}, base);
    scratch.satellites_m.push_back(&s.satPos_m);
    dd(k - 1) = scratch.sd_m.front() - scratch.sd_m[std::size_t(k)];
    if (phase) {
      scratch.others.push_back(g.ambiguities[members[std::size_t(k)].arcId]);
      scratch.wavelengths_m.push_back(s.wavelength_m(f));  // GLONASS FDMA: each its own (stored only then)
    }
  }
  NoiseModel noise = NoiseModel::doubleDifference(sigmas);  // Sigma = diag(s_k^2) + s_ref^2 1 1^T
  const double huberK = phase ? options_.phaseHuberK : options_.codeHuberK;
  const RobustKernel kernel = huberK > 0 ? RobustKernel::huber(std::sqrt(double(m)) + huberK) : RobustKernel::none();
  // The store outlives the graph (the builder holds it): the edge reads its positions in place.
  const DoubleDifferenceGroupEdge::SharedPositions shared{scratch.satellites_m, base};
  return std::make_unique<DoubleDifferenceGroupEdge>(g.positions[p], phase ? g.ambiguities[members.front().arcId] : nullptr,
                                                     scratch.others, scratch.ranges, shared, ref.wavelength_m(f),
                                                     scratch.wavelengths_m, dd, Eigen::VectorXd::Zero(m), std::move(noise),
                                                     kernel);
}

std::vector<char> GssmBuilder::movingGapPositions(const GssmState& st,
                                                 const std::vector<std::pair<std::size_t, std::size_t>>& gaps) const {
  const std::size_t n = st.positions_m.size();
  std::vector<char> gap(n, 0);
  for (const auto& [a, b] : gaps) {
    const double span_s = st.times[b + 1 < n ? b + 1 : b] - st.times[a > 0 ? a - 1 : a];
    const double predictedSpeed_mps =
        b > a ? (st.filterPositions_m[b] - st.filterPositions_m[a]).norm() / (st.times[b] - st.times[a]) : 0.0;
    if (span_s >= options_.movingGapMin_s && predictedSpeed_mps > options_.stationarySpeed_mps)
      std::fill(gap.begin() + std::ptrdiff_t(a), gap.begin() + std::ptrdiff_t(b + 1), 1);
  }
  return gap;
}

std::unique_ptr<Edge> GssmBuilder::makeMotionEdge(const GssmState& st, const GssmGraph& g, std::size_t p) const {
  // White jerk on every four consecutive positions of a chain without gaps > maxMotionGap_s.
  if (options_.jerkSqrtPsdH <= 0 || options_.jerkSqrtPsdV <= 0 || p < 3) return nullptr;
  for (std::size_t k = p - 2; k <= p; ++k)
    if (st.times[k] - st.times[k - 1] > options_.maxMotionGap_s) return nullptr;
  const Eigen::Vector4d t(0.0, st.times[p - 2] - st.times[p - 3], st.times[p - 1] - st.times[p - 3],
                          st.times[p] - st.times[p - 3]);
  if (!(t(1) > 0 && t(2) > t(1) && t(3) > t(2))) return nullptr;
  const Eigen::Matrix3d enu = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(st.positions_m[p - 1]));
  // A variance factor v (GssmOptions::reweightMotion) scales the PSD q, so the sqrt-PSD by sqrt(v).
  const double kH = p < st.motionFactorH.size() ? std::sqrt(double(st.motionFactorH[p])) : 1.0;
  const double kV = p < st.motionFactorV.size() ? std::sqrt(double(st.motionFactorV[p])) : 1.0;
  return std::make_unique<WhiteJerkEdge>(g.positions[p - 3], g.positions[p - 2], g.positions[p - 1], g.positions[p], t,
                                         enu, kH * options_.jerkSqrtPsdH, kV * options_.jerkSqrtPsdV);
}

bool filterRejectionsCredible(const rtk::TrajectoryEpoch& te, const rtk::FilterTrajectory& forward,
                              const rtk::MeasurementStore& store, double maxFraction) {
  if (maxFraction <= 0) return true;
  // With Doppler the filter's velocity, hence its prediction, is measured: mass rejections there
  // are NLOS onsets (the simulated canyons: 3-D RMS x1.1 with the rule applied to them too).
  if (epochHasRoverDoppler(store, te.storeEpoch)) return true;
  std::size_t rejected = 0;
  for (uint32_t k = te.firstDd; k < te.firstDd + te.numDd && k < forward.dds.size(); ++k)
    rejected += forward.dds[k].rejected && forward.dds[k].phase && !forward.dds[k].doppler;
  return double(rejected) <= maxFraction * double(te.phaseDds);
}

bool GssmBuilder::rangeRateAt(const GssmState& st, std::size_t p, gnss::SatId sat, double dt, std::size_t neighbour,
                              double& rate_mps) const {
  // Only a neighbour exactly dt away (no gap) and a satellite with Doppler there.
  if (p >= st.storeEpochs.size() || std::fabs(std::fabs(st.times[p] - st.times[neighbour]) - dt) > 1e-3) return false;
  const rtk::SatelliteRecord* s = store_.find(st.storeEpochs[p], sat);
  if (!s || s->slot[0].roverDoppler_Hz == 0) return false;
  rate_mps = rtk::roverRangeRate_mps(*s, st.positions_m[p], (s->satPos_m - st.positions_m[p]).normalized());
  return true;
}

std::unique_ptr<Edge> GssmBuilder::makeDopplerEdge(const GssmState& st, const GssmGraph& g, std::size_t p,
                                                   EdgeScratch& scratch) const {
  scratch.members.clear();
  const double sigma = options_.dopplerSigma_mps > 0 ? options_.dopplerSigma_mps : rtkOptions_.dopplerSigma_mps;
  if (options_.maxDopplerInterval_s <= 0 || sigma <= 0 || p == 0) return nullptr;
  const double dt = st.times[p] - st.times[p - 1];
  if (!(dt > 0) || dt > options_.maxDopplerInterval_s) return nullptr;
  const std::size_t e0 = st.storeEpochs[p - 1], e1 = st.storeEpochs[p];
  const Eigen::Vector3d &x0 = st.positions_m[p - 1], &x1 = st.positions_m[p];
  std::vector<DopplerMember>& members = scratch.doppler;
  members.clear();
  for (const rtk::SatelliteRecord* s1 = store_.begin(e1); s1 != store_.end(e1); ++s1) {
    const std::size_t k1 = std::size_t(s1 - store_.sats.data());
    if (!graphUsesSystem(rtkOptions_, s1->sat.sys) || s1->slot[0].roverDoppler_Hz == 0 ||
        (st.excluded[st.excludedIndex(k1, 0)] & kExcludedDoppler))
      continue;
    const rtk::SatelliteRecord* s0 = store_.begin(e0);
    while (s0 != store_.end(e0) && !(s0->sat == s1->sat)) ++s0;
    if (s0 == store_.end(e0) || s0->slot[0].roverDoppler_Hz == 0) continue;
    const Eigen::Vector3d l0 = (s0->satPos_m - x0).normalized(), l1 = (s1->satPos_m - x1).normalized();
    DopplerMember m;
    m.los = (l0 + l1).normalized();
    // The mean of the two epochs' range rates: the interval's mean velocity (trapezoid rule) ...
    const double r0 = rtk::roverRangeRate_mps(*s0, x0, l0), r1 = rtk::roverRangeRate_mps(*s1, x1, l1);
    m.rate_mps = 0.5 * (r0 + r1);
    // ... less its error dt^2/12 rdot'' (a turning car: cm/s), rdot'' at the midpoint from the
    // neighbours' rates, (r_-1 - r_0 - r_1 + r_2) / (2 dt^2) (exact for a quadratic rate).
    double rm = 0, r2 = 0;
    if (options_.dopplerCurvature && p >= 2 && rangeRateAt(st, p - 2, s1->sat, dt, p - 1, rm) &&
        rangeRateAt(st, p + 1, s1->sat, dt, p, r2))
      m.rate_mps -= (rm - r0 - r1 + r2) / 24.0;
    const double sn = std::max(std::sin(double(s1->el_rad)), 0.05);
    m.sigma_mps = sigma * std::sqrt(0.5 * (1.0 + 1.0 / (sn * sn)) * 0.5 * st.dopplerFactor[p]);  // filter's model, mean of two
    m.storeSat = uint32_t(k1);
    m.el = s1->el_rad;
    members.push_back(m);
    if (m.el > members.front().el) std::swap(members.front(), members.back());
  }
  if (members.size() < 2) return nullptr;
  const int m = int(members.size()) - 1;
  Eigen::MatrixXd u(m, 3);
  Eigen::VectorXd z(m), sigmas(m + 1);
  sigmas(0) = members.front().sigma_mps;
  for (int k = 1; k <= m; ++k) {
    const DopplerMember& mk = members[std::size_t(k)];
    u.row(k - 1) = -(mk.los - members.front().los).transpose();
    z(k - 1) = mk.rate_mps - members.front().rate_mps;
    sigmas(k) = mk.sigma_mps;
  }
  const RobustKernel kernel =
      options_.dopplerHuberK > 0 ? RobustKernel::huber(std::sqrt(double(m)) + options_.dopplerHuberK) : RobustKernel::none();
  for (const DopplerMember& mm : members) scratch.members.push_back({mm.storeSat, 0, 0, mm.sigma_mps});
  return std::make_unique<DopplerDisplacementGroupEdge>(g.positions[p - 1], g.positions[p], dt, std::move(u), std::move(z),
                                                        NoiseModel::doubleDifference(sigmas), kernel);
}

}  // namespace gss::graph
