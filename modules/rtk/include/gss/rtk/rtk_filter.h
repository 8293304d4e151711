#pragma once
/** @file rtk_filter.h
 *  The RTK extended Kalman filter of paper section II (RTKLIB's model). State: rover position
 *  (ECEF), velocity when dynamics are on, and one single-difference (rover - base) carrier bias per
 *  satellite and frequency slot, in cycles: B = N_r - N_b plus the SD receiver phase offset, which
 *  is common to a system and slot and cancels in every double difference. The state dimension
 *  follows the visible satellites: a map (satellite, slot) -> state index, states appended when an
 *  arc starts and removed (last state moved into the hole) when the arc ends; P is a dense matrix of
 *  the active size inside reused storage. Measurements per (system, slot): DD phase and DD code
 *  against a reference satellite (highest elevation, not newly reset), covariance D R_sd D^T with
 *  R_sd = diag(2 (a^2 + b^2/sin^2 el)) (rover + base) and code sigma = ratio * phase sigma. The same
 *  class runs backward: process() the epochs in reverse order. */
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/chi_square.h"
#include "gss/rtk/ambiguity_resolver.h"
#include "gss/rtk/filter_trajectory.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/rtk_options.h"

namespace gss::rtk {

/** Counters of one pass. */
struct FilterStats {
  std::size_t epochs = 0, floatEpochs = 0, fixedEpochs = 0, noSolution = 0;
  std::size_t postfitResets = 0, postfitCodeRejections = 0;
  std::size_t innovationTestRemovals = 0;  ///< rows the innovation test removed (counted in the two above too)
  std::size_t rejectedPhase = 0, rejectedCode = 0, biasResets = 0, holds = 0, arAttempts = 0;
  std::size_t lostResets = 0;  ///< restarts from SPP after every DD of an epoch was gated
  std::size_t largeVarianceResets = 0;  ///< position/velocity restarts from SPP (RtkOptions::resetPositionSigma_m)
  std::size_t fixResidualExclusions = 0;  ///< satellites partial AR left out for a fixed-state residual
};

class RtkFilter : private FixValidator {
 public:
  RtkFilter(const RtkOptions& opt, const MeasurementStore& store);
  /** Processes store epoch `e` (call in increasing order for forward, decreasing for backward)
   *  and appends its result to `out`. */
  void process(std::size_t e, FilterTrajectory& out);
  const FilterStats& stats() const { return stats_; }
  /** What the trajectory keeps besides the per-epoch summary (see TrajectoryDetail); Summary when
   *  only a .pos file is wanted. */
  void setDetail(TrajectoryDetail d) { detail_ = d; }
  /** true: Full, false: Summary. */
  void setRecordDetails(bool on) { detail_ = on ? TrajectoryDetail::Full : TrajectoryDetail::Summary; }
  int stateSize() const { return n_; }
  /** Read access for tests. */
  Eigen::Ref<const Eigen::VectorXd> state() const { return x_.head(n_); }
  Eigen::Ref<const Eigen::MatrixXd> covariance() const { return P_.topLeftCorner(n_, n_); }
  /** State index of a satellite-slot bias, -1 if none. */
  int biasIndex(gnss::SatId sat, int slot) const;

  /** Workspace of kalmanUpdate (kept by the caller so updates do not allocate once sized). */
  struct KalmanWorkspace {
    Eigen::MatrixXd Y, S;
    Eigen::VectorXd z, dx;
  };
  /** Dense Kalman measurement update of x (size n) and P with innovations v, H (m x n) and R:
   *  S = H P H^T + R = L L^T, Y = L^-1 H P, x += Y^T L^-1 v, P -= Y^T Y (the textbook
   *  K = P H^T S^-1 form, factored). Returns false (nothing changed) if S is not positive definite.
   *  After the call ws.dx holds the state correction. Public for the textbook-KF unit test. */
  static bool kalmanUpdate(Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::MatrixXd> P,
                           const Eigen::Ref<const Eigen::VectorXd>& v, const Eigen::Ref<const Eigen::MatrixXd>& H,
                           const Eigen::Ref<const Eigen::MatrixXd>& R, KalmanWorkspace& ws);

 private:
  struct BiasSlot {
    gnss::SatId sat;
    uint8_t slot = 0;
    uint32_t arcId = 0;
    int64_t lastSeen = 0;  ///< processing step of the last measurement
    int lock = 0;          ///< epochs since the arc (re)started in this pass
    gnss::GpsTime lockStart;  ///< epoch of the (re)start
    bool resetNow = false;
  };
  /** A satellite-slot measurement of this epoch, zero-difference residuals already differenced SD. */
  struct SdObs {
    gnss::SatId sat;
    int slot = 0;
    double el_rad = 0;
    int state = -1;        ///< bias state index
    double phase_m = 0, code_m = 0;  ///< SD residuals (obs - model) without the bias term
    double varPhase_m2 = 0, varCode_m2 = 0;
    double lambda_m = 0;
    double initialBias_cyc = 0;      ///< Phi_sd - P_sd / lambda, for a reset
    double doppler_mps = 0;          ///< -lambda D - e.v_sat + c dts_dot - Sagnac rate = -e.v_r + c dtr_dot
    double varDoppler_m2 = 0;        ///< 0: no Doppler row
    Eigen::Vector3d los = Eigen::Vector3d::Zero();  ///< unit vector rover -> satellite
  };
  struct Row {
    int obs = 0, ref = 0;  ///< SdObs indices
    bool phase = true;
    bool doppler = false;  ///< between-satellite rover Doppler (phase false)
    bool rejected = false;
    double innovation = 0;
  };

  bool initialise(const EpochRecord& ep);
  void predict(const EpochRecord& ep, double dt);
  /** Position and velocity restart from the epoch's verified SPP when the predicted position sigma
   *  exceeds RtkOptions::resetPositionSigma_m (kinematic with dynamics; see the option). */
  void restartPositionIfVarianceLarge(const EpochRecord& ep);
  void manageBiases(std::size_t e);
  void addState(int slotKey, const BiasSlot& info, double value, double var);
  void removeState(int index);
  void resetState(int index, double value, double var);
  void ensureCapacity(int n);
  void buildObservations(std::size_t e);
  void buildRows();
  void buildDopplerRows();
  /** Restarted biases take the value that zeroes their DD phase innovation (biasInitFromPrediction). */
  void initBiasesFromPrediction();
  /** Huber inflation of code/Doppler rows of R against the predicted innovation variance. */
  void inflateOutlyingRows(int m);
  /** adaptiveWeights: scales R per row type by the innovation-based variance factor. */
  void scaleWeightsFromInnovations(int m);
  bool update(TrajectoryEpoch& te, FilterTrajectory& out);
  /** Index into rows_ of the DD failing the post-fit test (largest |res|/sigma; of the Doppler
   *  rows only if `dopplerOnly`), or -1. */
  int worstPostfit(const TrajectoryEpoch& te, const FilterTrajectory& out, bool dopplerOnly) const;
  /** Index into rows_ of the row the innovation test removes (RtkOptions::innovationTestAlpha), or
   *  -1; reads the factor of S and L^-1 v the last update() left in ws_. */
  int worstInnovation();
  void updateWithPostfitTest(TrajectoryEpoch& te, FilterTrajectory& out, bool& ok);
  /** A phase row removed by the post-fit or innovation test: its satellite's bias restarts as a new
   *  arc (in the state and in the backup the test repeats the update from). */
  void restartBias(const SdObs& d, const SdObs& ref);
  void resolveAmbiguities(std::size_t e, TrajectoryEpoch& te, FilterTrajectory& out);
  /** FixValidator (RtkOptions::arFixedResidualSigmaFactor): the epoch's phase and code DD residuals
   *  at the fixed state, res_fix = res - H dx_fix, each within k of its sigma; else the satellite of
   *  the worst phase row is named. Reads the post-fit residuals at fixCheckDds_. */
  bool acceptFix(const Eigen::Ref<const Eigen::VectorXd>& dxFixed, gnss::SatId& offender) override;
  void holdAmbiguities(const ArResult& ar);
  double phaseVariance(const SatelliteRecord& s) const;
  /** Code sigma / phase sigma of this epoch (codePhaseRatio .. codePhaseRatioConverged, see options). */
  double codeRatio() const;
  /** h P h^T + R of the DD phase row of obs_ i against reference ref (position and both biases). */
  double phaseInnovationVariance_m2(int i, int ref) const;

  RtkOptions opt_;
  const MeasurementStore& store_;
  AmbiguityResolver resolver_;
  int nBase_ = 3;  ///< 3 (position) or 6 (with velocity)
  int n_ = 0;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::vector<int> stateOfKey_;        // denseIndex * kMaxFreqSlots + slot -> state index or -1
  std::vector<BiasSlot> slotOfState_;  // state index - nBase_ -> bias info
  bool initialised_ = false;
  TrajectoryDetail detail_ = TrajectoryDetail::Full;
  std::vector<uint32_t> arcBias_;  ///< Graph detail: arc id -> its record in out.biases (UINT32_MAX: none)
  /** Graph detail: (arc, reference arc) -> the DD integer last kept; a fix is kept only when its
   *  pair is new or its integer changed (the graph tests each hypothesis once). */
  std::unordered_map<uint64_t, int32_t> keptFixes_;
  void keepGraphDetails(TrajectoryEpoch& te, FilterTrajectory& out);
  int64_t step_ = 0;
  gnss::GpsTime lastTime_;
  int consecutiveFixes_ = 0;
  int epochsSinceInit_ = 0;  ///< epochs processed since initialise() (codeRatio)
  bool dopplerSeen_ = false;  ///< a Doppler row has been formed in this pass (predict's velocity model)
  std::vector<SdObs> obs_;
  std::vector<Row> rows_;
  std::vector<ArCandidate> cands_;
  const DdRecord* fixCheckDds_ = nullptr;  ///< acceptFix: this epoch's DD records (parallel to rows_)
  std::vector<char> usedObs_;
  std::vector<char> codeExcluded_;  // per obs_: code DD removed by the post-fit test this epoch
  std::vector<char> dopplerExcluded_;  // per obs_: Doppler row removed by the post-fit test this epoch
  Eigen::MatrixXd H_, R_, HP_;
  Eigen::VectorXd v_, xBackup_;
  Eigen::MatrixXd PBackup_;
  KalmanWorkspace ws_;
  gnss::ChiSquareLimits innovationLimits_;
  Eigen::MatrixXd inverseFactor_, inverseS_;  ///< worstInnovation's L^-1 and S^-1
  Eigen::VectorXd snooping_;                  ///< worstInnovation's S^-1 v
  std::vector<int> updateRow_;                ///< worstInnovation: rows_ index -> row of the update (-1: rejected)
  FilterStats stats_;
};

}  // namespace gss::rtk
