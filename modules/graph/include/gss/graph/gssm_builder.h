#pragma once
/** @file gssm_builder.h
 *  The graphical state space model of a whole session (paper sec. III, eq. 19-24) as a factor
 *  graph: one PositionVertex per epoch with a forward-filter solution (linearised at the filter's
 *  fixed position where fixed, else its float), one constant single-difference AmbiguityVertex per
 *  arc, per epoch and (system, slot) one DD phase group and one DD code group against the graph's
 *  own reference (highest elevation) with the full covariance D R_sd D^T, white-jerk motion edges
 *  on consecutive positions and an optional weak position prior. Gauge: the SD ambiguities of a
 *  (system, slot) are seen only as differences (GLONASS FDMA: their common shift c only weakly,
 *  through (lambda_ref - lambda_k) c, < 1 mm per cycle), so in every connected component of arcs
 *  (arcs linked by sharing a DD group) one arc is held fixed (the pivot, the longest arc).
 *
 *  The graph's structure is frozen once an Optimizer is built on it, so the solver keeps what
 *  changes between solves (values, fixed integers, variance factors, excluded measurements) in a
 *  GssmState and rebuilds the graph from it. */
#include <array>
#include <cstdint>
#include <map>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/time.h"
#include "gss/graph/edges.h"
#include "gss/graph/graph.h"
#include "gss/graph/gssm_options.h"
#include "gss/rtk/filter_trajectory.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/rtk_options.h"
#include "gss/rtk/slip_detector.h"

namespace gss::graph {

/** Systems the graph uses (phase, code and Doppler groups): those of rtk.systems. GLONASS FDMA
 *  too: its phase groups carry one wavelength per satellite (DoubleDifferenceGroupEdge). */
bool graphUsesSystem(const rtk::RtkOptions& rtkOptions, gnss::GnssSystem sys);
/** Systems whose arcs take part in integer AR and whose DDs count for Q=1 (GssmOptions::minFixedDds):
 *  GLONASS only with rtk.glonass_ar, exactly as the filter (inter-frequency phase biases of mixed
 *  receivers are not integer; float, an arc's ambiguity absorbs them). */
bool arEligibleSystem(const rtk::RtkOptions& rtkOptions, gnss::GnssSystem sys);

/** Role of an arc's ambiguity in the graph. */
enum class ArcRole : uint8_t {
  Unused = 0,  ///< in no DD group (no vertex)
  Free,        ///< float unknown
  Pivot,       ///< held at its filter value: the gauge of its component
  Fixed,       ///< held at anchor + integer after validated AR
};

/** Bits of GssmState::excluded (and of the window's per-epoch copies): the graph's post-fit test
 *  excluded the SD's phase / code / Doppler (slot 0: the pair ending at this epoch) row, or the
 *  forward filter's gate rejected its phase / code DD (GssmOptions::useFilterRejections) until
 *  GssmBuilder::readmitFilterRejections clears the bit. */
constexpr uint8_t kExcludedPhase = 1, kExcludedCode = 2, kExcludedDoppler = 4, kPhaseRejectedByFilter = 8,
                  kCodeRejectedByFilter = 16;

/** What persists across graph rebuilds. Arc-indexed vectors use the arc id (0 unused). */
struct GssmState {
  // per position (epochs with a forward-filter solution, in time order)
  std::vector<uint32_t> storeEpochs;
  std::vector<gnss::GpsTime> times;
  std::vector<Eigen::Vector3d> positions_m;        ///< current values (linearisation points)
  std::vector<Eigen::Vector3d> filterPositions_m;  ///< the filter's, for the weak prior
  std::vector<float> phaseFactor, codeFactor, dopplerFactor;  ///< variance factors (Doppler: of the pair ending here)
  /** Variance factors of the white-jerk edge ending at this position, horizontal and vertical. */
  std::vector<float> motionFactorH, motionFactorV;
  // per arc id
  std::vector<double> ambiguity_cyc;  ///< current values (SD, cycles)
  std::vector<ArcRole> role;
  std::vector<uint32_t> anchor;       ///< held arc its integer is relative to (itself when held)
  std::vector<float> fixRatio;        ///< ratio of the AR step that fixed the arc
  std::vector<uint32_t> arcEpochs;    ///< epochs in which the arc is in a phase group
  /** The store's satellite records from firstRecord on (the first position's epoch) to the last
   *  position's epoch have an entry in the next two (indexed by excludedIndex): a segment of a long
   *  session (gssm_segments.h) holds only its own records' share. */
  std::size_t firstRecord = 0;
  // per store satellite record and slot: the kExcluded* bits below
  std::vector<uint8_t> excluded;
  /** Per store satellite record and slot: its arc id (the slip detector's, until the graph splits
   *  an arc at a jump of its residuals: an undetected slip or an NLOS onset). */
  std::vector<uint32_t> arcOf;
  /** Integer clusters over arc ids (weighted union-find): N_a = N_parent + offset. Arcs of one
   *  satellite-frequency, or of one (system, slot) seen as a DD, differ by integers; a validated
   *  integer difference joins their clusters. Held arcs (the pivot and the arcs fixed against it)
   *  form their anchor's cluster; other clusters are tied by AmbiguityCombinationEdges (N_a - N_root = offset). */
  /** Mutable: clusterRoot() compresses the paths it walks (roots and offsets to them unchanged). */
  mutable std::vector<uint32_t> clusterParent;
  mutable std::vector<int32_t> clusterOffset_cyc;
  /** Validated integer combinations of more arcs (LAMBDA's decorrelated combinations neither
   *  resolving an arc nor a difference of two): sum_i c_i N_i = value over the arcs and
   *  coefficients [first, first + size) of combinationArcs / combinationCoefficients. */
  struct IntegerCombination {
    uint32_t first = 0;
    uint16_t size = 0;
    double value_cyc = 0;
  };
  std::vector<IntegerCombination> combinations;
  std::vector<uint32_t> combinationArcs;
  std::vector<int32_t> combinationCoefficients;
  /** Root of a's cluster and N_a - N_root [cycles]. Every arc on the way is re-linked to the root
   *  (path compression: the joins do not balance, and a long session chains thousands of arcs). */
  uint32_t clusterRoot(uint32_t a, int64_t& offset_cyc) const {
    offset_cyc = 0;
    uint32_t root = a;
    while (root < clusterParent.size() && clusterParent[root] != root) {
      offset_cyc += clusterOffset_cyc[root];
      root = clusterParent[root];
    }
    // Second walk: each node's offset to the root is what is left of the total.
    for (int64_t left = offset_cyc; a != root && a < clusterParent.size();) {
      const uint32_t next = clusterParent[a];
      const int64_t own = clusterOffset_cyc[a];
      clusterParent[a] = root;
      clusterOffset_cyc[a] = int32_t(left);
      left -= own;
      a = next;
    }
    return root;
  }
  bool sameCluster(uint32_t a, uint32_t b) const {
    int64_t oa, ob;
    return clusterRoot(a, oa) == clusterRoot(b, ob);
  }
  /** Records N_a = N_b + difference_cyc; false when already in one cluster (nothing changes). */
  bool joinClusters(uint32_t a, uint32_t b, int64_t difference_cyc) {
    int64_t oa, ob;
    const uint32_t ra = clusterRoot(a, oa), rb = clusterRoot(b, ob);
    if (ra == rb) return false;
    // N_ra = N_a - oa = N_b + d - oa = N_rb + ob + d - oa.
    clusterParent[ra] = rb;
    clusterOffset_cyc[ra] = int32_t(ob + difference_cyc - oa);
    return true;
  }

  std::size_t numArcs() const { return role.size(); }
  /** Appends a free arc with this value; returns its id. */
  uint32_t addArc(double value_cyc) {
    ambiguity_cyc.push_back(value_cyc);
    role.push_back(ArcRole::Unused);
    anchor.push_back(0);
    fixRatio.push_back(0.0f);
    arcEpochs.push_back(0);
    clusterParent.push_back(uint32_t(role.size() - 1));
    clusterOffset_cyc.push_back(0);
    return uint32_t(role.size() - 1);
  }
  std::size_t excludedIndex(std::size_t storeSat, int slot) const {
    return (storeSat - firstRecord) * rtk::kMaxFreqSlots + std::size_t(slot);
  }
};

/** One SD member of a DD group (index 0 of a group = its reference). 16 bytes: a day of 1 Hz G,E
 *  L1+L2 holds ~5M of them (phase, code and Doppler); the slot (< rtk::kMaxFreqSlots) shares a
 *  word with the store record index (29 bits: 5e8 records). */
struct GssmMember {
  static constexpr uint32_t kMaxStoreSat = (1u << 29) - 1;
  uint32_t storeSat : 29;
  uint32_t slot : 3;
  uint32_t arcId = 0;
  double sigma_m = 0;  ///< SD sigma used (variance factor included)
  GssmMember() : storeSat(0), slot(0) {}
  GssmMember(uint32_t storeSat_, uint32_t slot_, uint32_t arcId_, double sigma)
      : storeSat(storeSat_ & kMaxStoreSat), slot(slot_ & 7u), arcId(arcId_), sigma_m(sigma) {}
};
static_assert(sizeof(GssmMember) == 16, "GssmMember: keep it at 16 bytes");

/** Post-fit residuals of a DD group's SDs with the common mode (receiver-clock-like, the
 *  reference's error) removed, in sigmas: from the group's DD residuals r_k = e_k - e_ref (k = 1..m,
 *  what its edge's evaluateError gives), v_ref = 0, v_k = -r_k, c = sum v_i / s_i^2 / sum 1 / s_i^2,
 *  u_i = |v_i - c| / s_i for the m + 1 members (reference first). With `commonModeOf`, c is the mean
 *  over the members it marks only (an outlier among the others does not shift it). */
void groupPostfitResiduals(const Eigen::VectorXd& r, const GssmMember* members, std::vector<double>& u,
                           const std::vector<char>* commonModeOf = nullptr);
/** The same signed and in metres: v_i - c. */
void groupResidualsWithoutCommonMode(const Eigen::VectorXd& r, const GssmMember* members, std::vector<double>& v_m,
                                     const std::vector<char>* commonModeOf = nullptr);

/** One DD group edge of the built graph (phase, code, or Doppler between positions - 1 and this). */
struct GssmGroup {
  enum Type : uint8_t { Phase, Code, Doppler };
  uint32_t position = 0;  ///< index into GssmState positions
  bool phase = true;
  Type type = Phase;
  uint8_t system = 0, slot = 0;  ///< phase and code groups: gnss::GnssSystem and frequency slot
  uint32_t firstMember = 0;
  uint16_t numMembers = 0;  ///< reference included
  uint32_t edgeIndex = 0;   ///< index of `edge` in the graph's edges
  const Edge* edge = nullptr;
};

/** A white-jerk edge of the built graph: the last of its four positions and its edge index. */
struct GssmMotionEdge {
  uint32_t position = 0;
  uint32_t edgeIndex = 0;
};

/** Whether the filter's innovation-gate rejections of epoch `te` are taken: not when the epoch has
 *  no Doppler and its rejected phase DDs exceed `maxFraction` of the phase DDs the filter formed
 *  (GssmOptions::filterRejectionMaxFraction; <= 0: always). */
bool filterRejectionsCredible(const rtk::TrajectoryEpoch& te, const rtk::FilterTrajectory& forward,
                              const rtk::MeasurementStore& store, double maxFraction);

/** An inter-system difference edge of the built graph (GssmOptions::interSystemDifferences): its
 *  position, slot and type, its members (all systems', in system order) and edge index. */
struct GssmCrossEdge {
  uint32_t position = 0;
  uint8_t slot = 0;
  bool phase = true;
  uint32_t firstMember = 0;
  uint16_t numMembers = 0;
  uint32_t edgeIndex = 0;
};

/** A built graph with the indexes the solver needs to read it back. */
struct GssmGraph {
  Graph graph;
  std::vector<PositionVertex*> positions;
  std::vector<AmbiguityVertex*> ambiguities;  ///< by arc id (nullptr: no vertex)
  std::vector<GssmGroup> groups;
  std::vector<GssmMember> members;
  std::vector<GssmMotionEdge> motion;
  std::size_t motionEdges = 0, dopplerEdges = 0;
  std::vector<GssmCrossEdge> crossEdges;
  std::vector<GssmMember> crossMembers;
  /** Inter-system bias vertices by key (phase or code, slot, the two systems, and for phase the
   *  two gauge components' anchors). */
  std::map<std::array<uint32_t, 5>, InterSystemBiasVertex*> interSystemBiases;
};

class GssmBuilder {
 public:
  GssmBuilder(const rtk::RtkOptions& rtkOptions, const GssmOptions& options, const rtk::MeasurementStore& store);

  /** Positions from the forward pass (run with details), ambiguities from its bias records (the
   *  smallest-sigma record of each arc; else Phi_sd - P_sd / lambda); no arc held yet. */
  GssmState initialState(const rtk::FilterTrajectory& forward, const std::vector<rtk::ArcInfo>& arcs) const;

  /** Gauge: union-find of the arcs sharing phase groups (with the current exclusions); every
   *  component without a held arc gets its longest arc as pivot; every arc's anchor is set. Also
   *  marks arcs in no group Unused and counts arcEpochs. Returns the number of components. */
  std::size_t updateGauge(GssmState& state) const;

  /** Builds the graph of `state` (call updateGauge first). Its DD group edges read the satellite
   *  and base positions of the store in place (DoubleDifferenceGroupEdge::SharedPositions): the
   *  store's records must not change or move while the graph lives (a window store refilled per
   *  solve: free the old graph first). */
  void build(const GssmState& state, GssmGraph& out) const;

  /** Puts `edge` at index `edgeIndex` of the graph's edges in place of the edge there; false if it
   *  cannot (e.g. its vertices are not among the old edge's, so the Hessian pattern would change). */
  using EdgeReplacer = std::function<bool(std::size_t edgeIndex, std::unique_ptr<Edge> edge)>;
  /** Brings a graph built by build() up to date with `state` without rebuilding it, when only
   *  variance factors, exclusions and values changed (same roles and anchors: updateGauge changed
   *  nothing): every DD group whose members or sigmas changed, every Doppler group and every motion
   *  edge (both depend on the positions) is made again exactly as build() makes it and handed to
   *  `replace`; the edges keep their vertices or lose some, so H keeps its pattern (a superset) and
   *  the optimiser its symbolic analysis. Returns false when the structure changed (a group fell
   *  below two members, or `replace` refused): then the graph is half updated and must be rebuilt. */
  bool refresh(const GssmState& state, GssmGraph& graph, const EdgeReplacer& replace) const;

  /** Code sigma / phase sigma of the code groups at a position: GssmOptions::codePhaseRatio, or
   *  codePhaseRatioWithoutDoppler when no satellite of the epoch has a rover Doppler. */
  double codePhaseRatioAt(const GssmState& state, std::size_t position) const;

  /** Members of the DD groups of one position and (system, slot, type): SDs with phase and code,
   *  an arc, not excluded (withFilterRejections: the ones the filter's gate alone excluded are
   *  members too); the highest elevation first (the reference). */
  void groupMembers(const GssmState& state, std::size_t position, gnss::GnssSystem sys, int slot, bool phase,
                    std::vector<GssmMember>& out, bool withFilterRejections = false) const;
  /** Whether store record `record`, slot `slot` is a group member: phase and code, an arc, none of
   *  `excludedBits` set (groupMembers' test, without the sigma). */
  bool isGroupMember(const GssmState& state, std::size_t record, int slot, uint8_t excludedBits) const;

  /** The forward filter's gate rejections are tested against the graph's solution `g` (its vertex
   *  values): each group is made again with the rejected SDs of its position, and a rejected SD
   *  whose common-mode-free residual (groupPostfitResiduals) is within maxNormalised sigmas joins
   *  the graph again (its bit 8 / 16 cleared). The filter gates against its own prediction: after
   *  it drifted (a canyon bridged by its dynamics) it rejects good phase and code as well. Phase SDs
   *  of arcs without a vertex (every epoch rejected) stay out. Returns the SDs readmitted. */
  std::size_t readmitFilterRejections(GssmState& state, const GssmGraph& g, double maxNormalised) const;

 private:
  struct DopplerMember {
    Eigen::Vector3d los;
    double rate_mps, sigma_mps;
    float el;
    uint32_t storeSat;
  };
  /** Buffers reused from edge to edge while building (no per-edge heap churn beyond the edge). */
  struct EdgeScratch {
    std::vector<GssmMember> members;
    std::vector<DoubleDifferenceRange> ranges;
    std::vector<AmbiguityVertex*> others;
    std::vector<double> sd_m;  // SD measurement minus rho(s, b), per member
    std::vector<double> wavelengths_m;  // phase: per non-reference member (FDMA)
    std::vector<const Eigen::Vector3d*> satellites_m;  // the members' store positions (the edge reads them in place)
    std::vector<DopplerMember> doppler;
    std::vector<GssmMember> systemMembers;  // groupMembers of one system (inter-system edges)
    std::vector<InterSystemDifferenceEdge::Member> crossMembers;
    std::vector<InterSystemBiasVertex*> biases;
  };

  /** Members of the inter-system edge of position p, slot f and type: every used system's
   *  groupMembers, in system order, when at least two systems have one (else `out` empty). */
  void crossSystemMembers(const GssmState& state, std::size_t p, int f, bool phase, EdgeScratch& scratch,
                          std::vector<GssmMember>& out) const;
  /** The inter-system edge of `members` (crossSystemMembers of p, f); nullptr when fewer than two
   *  systems or a bias vertex is missing and `g` may not grow (refresh). */
  std::unique_ptr<Edge> makeCrossEdge(const GssmState& state, GssmGraph& g, std::size_t p, int f, bool phase,
                                      const std::vector<GssmMember>& members, EdgeScratch& scratch,
                                      bool mayAddVertices) const;

  /** The DD group edge of scratch.members (groupMembers of position p, slot f); nullptr when fewer
   *  than two members or a phase member's arc has no vertex. */
  std::unique_ptr<Edge> makeGroupEdge(const GssmGraph& g, std::size_t p, int f, bool phase, EdgeScratch& scratch) const;
  /** The Doppler displacement group between positions p - 1 and p (nullptr: none); its members in
   *  scratch.members. */
  std::unique_ptr<Edge> makeDopplerEdge(const GssmState& state, const GssmGraph& g, std::size_t p,
                                        EdgeScratch& scratch) const;
  /** Range rate of `sat` at position p (its rover Doppler), if p exists, lies dt from `neighbour`
   *  and has that satellite's Doppler. */
  bool rangeRateAt(const GssmState& state, std::size_t p, gnss::SatId sat, double dt, std::size_t neighbour,
                   double& rate_mps) const;
  /** Positions inside a moving gap (GssmOptions::movingGapMin_s): those of the runs [a, b] without a
   *  phase or code DD (`gaps`) that are long enough and along which the forward prediction moves. */
  std::vector<char> movingGapPositions(const GssmState& state,
                                       const std::vector<std::pair<std::size_t, std::size_t>>& gaps) const;
  /** NoReverseEdges through every run [a, b] without a DD (GssmOptions::noReverseSigma_m). */
  void addNoReverseEdges(const GssmState& state, const std::vector<std::pair<std::size_t, std::size_t>>& gaps,
                         GssmGraph& g) const;
  /** The white-jerk edge on positions p - 3 .. p (nullptr: none, e.g. across a gap). */
  std::unique_ptr<Edge> makeMotionEdge(const GssmState& state, const GssmGraph& g, std::size_t p) const;

  rtk::RtkOptions rtkOptions_;
  GssmOptions options_;
  const rtk::MeasurementStore& store_;
};

}  // namespace gss::graph
