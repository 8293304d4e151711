#pragma once
/** @file edges.h
 *  The edges of the graphical state space model (paper sec. III, eq. 19-23):
 *  position prior (the "priori factor"), double-difference phase and code (the "double-difference
 *  measurement factor", C_c = -DE, C_b = lambda D), and motion edges between positions. */
#include <gss/graph/edge.h>

#include <Eigen/Core>
#include <memory>
#include <utility>
#include <vector>

namespace gss::graph {

/** Range from a receiver at x to a satellite at s, with the Sagnac (earth rotation during
 *  signal flight) term: rho = |s - x| + omega_e (s_x x_y - s_y x_x) / c. */
double geometricRange_m(const Eigen::Vector3d& sat_m, const Eigen::Vector3d& rx_m);
/** d rho / d x = -(s - x)/|s - x| + omega_e/c (-s_y, s_x, 0). */
Eigen::RowVector3d geometricRangeGradient(const Eigen::Vector3d& sat_m, const Eigen::Vector3d& rx_m);

/** One satellite of a double difference as seen from rover and base: satellite ECEF positions
 *  at the two signal emission times (they differ by the receivers' distance / c). */
struct SatelliteGeometry {
  Eigen::Vector3d atRover_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d atBase_m = Eigen::Vector3d::Zero();
};

/** Unary prior on a position: r = x - prior (eq. 23, rows "I X_c = X_c^+"). */
class PositionPriorEdge : public Edge {
 public:
  PositionPriorEdge(PositionVertex* x, const Eigen::Vector3d& prior_m, NoiseModel noise,
                    RobustKernel kernel = RobustKernel::none());
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "PositionPrior"; }

 private:
  Eigen::Vector3d prior_m_;
};

/** Unary prior on an ambiguity [cycles] (weak priors, or tests). */
class AmbiguityPriorEdge : public Edge {
 public:
  AmbiguityPriorEdge(AmbiguityVertex* n, double prior_cyc, double sigma_cyc);
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "AmbiguityPrior"; }

 private:
  double prior_cyc_;
};

/** Integer combination of ambiguities [cycles]: r = sum_i c_i n_i - value. With a tight sigma it
 *  holds a validated integer combination of arcs none of which is determined alone (a DD ambiguity
 *  whose SD arcs are not resolved, a window's decorrelated combinations); n_i - n_j = k is the
 *  two-arc case. The arcs may be observed together, so they cannot share one vertex. */
class AmbiguityCombinationEdge : public Edge {
 public:
  AmbiguityCombinationEdge(const std::vector<AmbiguityVertex*>& ambiguities, std::vector<double> coefficients,
                           double value_cyc, double sigma_cyc);
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "AmbiguityCombination"; }

 private:
  std::vector<double> coefficients_;
  double value_cyc_;
};

/** Relative position: r = (x_j - x_i) - measured (a baseline or odometry increment). */
class PositionDifferenceEdge : public Edge {
 public:
  PositionDifferenceEdge(PositionVertex* xi, PositionVertex* xj, const Eigen::Vector3d& measured_m,
                         NoiseModel noise);
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "PositionDifference"; }

 private:
  Eigen::Vector3d measured_m_;
};

/** Double-difference range between rover x and fixed base b for satellites i (the pair's
 *  first) and j:  DDrho(x) = [rho(s_i^r, x) - rho(s_i^b, b)] - [rho(s_j^r, x) - rho(s_j^b, b)].
 *  Evaluated as the variation from the base, |s - x| - |s - b| = (b - x).(2s - x - b) /
 *  (|s - x| + |s - b|), plus constants: this keeps ~1e-13 m precision where differencing two
 *  2e7 m ranges would leave ~1e-8 m of rounding noise in the cost (which would blind the LM gain
 *  ratio near the minimum). */
class DoubleDifferenceRange {
 public:
  DoubleDifferenceRange(const SatelliteGeometry& i, const SatelliteGeometry& j, const Eigen::Vector3d& base_m);
  double value_m(const Eigen::Vector3d& x_m) const;
  /** d DDrho / dx = -(e_i - e_j)^T (+ Sagnac terms); e = unit LOS receiver -> satellite. */
  Eigen::RowVector3d gradient(const Eigen::Vector3d& x_m) const;

  /** rho(s, x) - rho(s, b) with the precise difference formula (Sagnac included). */
  static double rangeChange_m(const Eigen::Vector3d& sat_m, double satToBase_m, const Eigen::Vector3d& x_m,
                              const Eigen::Vector3d& base_m);

 private:
  friend class DoubleDifferenceGroupEdge;
  Eigen::Vector3d satI_m_, satJ_m_, base_m_;
  double satIToBase_m_, satJToBase_m_;  // |s^r - b|
  double constant_m_;  // [rho(s_i^r, b) - rho(s_i^b, b)] - [rho(s_j^r, b) - rho(s_j^b, b)]
};

/** DD carrier phase, one pair:  r = lambda (N_i - N_j) + DDrho(x) + corrections - DDphase
 *  [m], N = single-difference ambiguities [cycles]. J_x = -(e_i - e_j)^T, J_Ni = lambda,
 *  J_Nj = -lambda. Pairs sharing a reference satellite are correlated: use this edge only with a
 *  decorrelated noise, or DoubleDifferencePhaseGroupEdge (exact). */
class DoubleDifferencePhaseEdge : public Edge {
 public:
  DoubleDifferencePhaseEdge(PositionVertex* x, AmbiguityVertex* ni, AmbiguityVertex* nj,
                            const DoubleDifferenceRange& range, double wavelength_m,
                            double ddPhase_m, double corrections_m, double sigma_m,
                            RobustKernel kernel = RobustKernel::none());
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "DoubleDifferencePhase"; }

 private:
  DoubleDifferenceRange range_;
  double wavelength_m_, ddPhase_m_, corrections_m_;
};

/** DD pseudorange, one pair: r = DDrho(x) + corrections - DDcode [m]. */
class DoubleDifferenceCodeEdge : public Edge {
 public:
  DoubleDifferenceCodeEdge(PositionVertex* x, const DoubleDifferenceRange& range, double ddCode_m,
                           double corrections_m, double sigma_m, RobustKernel kernel = RobustKernel::none());
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "DoubleDifferenceCode"; }

 private:
  DoubleDifferenceRange range_;
  double ddCode_m_, corrections_m_;
};

/** Covariance of the m DDs "ref - k" built from independent single differences with standard
 *  deviations sdSigma (index 0 = reference): Sigma = diag(s_k^2) + s_ref^2 1 1^T. */
Eigen::MatrixXd doubleDifferenceCovariance(const Eigen::VectorXd& sdSigma_m);

/** All DDs of one epoch/system/frequency against one reference satellite, with their full
 *  covariance (whitened by its Cholesky factor); one implementation for phase and code.
 *  Phase (vertices x, N_ref, N_1..N_m):  r_k = lambda (N_ref - N_k) + DDrho_k(x) + corr_k - DD_k;
 *  code  (vertex x only):                r_k = DDrho_k(x) + corr_k - DD_k,  k = 1..m [m].
 *  GLONASS FDMA (every satellite its own wavelength; eq. 19-23's C_b = lambda D becomes
 *  D diag(lambda_j)):  r_k = lambda_ref N_ref - lambda_k N_k + DDrho_k(x) + corr_k - DD_k, so a
 *  common shift c of the SD ambiguities moves r_k by (lambda_ref - lambda_k) c: weakly observable.
 *  The ranges must share the reference satellite and the base (std::invalid_argument otherwise):
 *  they are kept once (copied, or read in place: SharedPositions), with 3 words per member, and the
 *  reference's range change is evaluated once per evaluation instead of m times. */
class DoubleDifferenceGroupEdge : public Edge {
 public:
  /** Phase group (nRef non-null, one ambiguity per member). */
  DoubleDifferenceGroupEdge(PositionVertex* x, AmbiguityVertex* nRef, const std::vector<AmbiguityVertex*>& nOthers,
                            std::vector<DoubleDifferenceRange> ranges, double wavelength_m, Eigen::VectorXd dd_m,
                            Eigen::VectorXd corrections_m, const Eigen::MatrixXd& covariance_m2,
                            RobustKernel kernel = RobustKernel::none());
  /** Code group (no ambiguities). */
  DoubleDifferenceGroupEdge(PositionVertex* x, std::vector<DoubleDifferenceRange> ranges, Eigen::VectorXd dd_m,
                            Eigen::VectorXd corrections_m, const Eigen::MatrixXd& covariance_m2,
                            RobustKernel kernel = RobustKernel::none());
  /** Phase and code groups with the noise model given (e.g. NoiseModel::doubleDifference of the SD
   *  sigmas: the same information as the covariance form, O(m) storage and whitening). */
  DoubleDifferenceGroupEdge(PositionVertex* x, AmbiguityVertex* nRef, const std::vector<AmbiguityVertex*>& nOthers,
                            const std::vector<DoubleDifferenceRange>& ranges, double wavelength_m,
                            const Eigen::VectorXd& dd_m, const Eigen::VectorXd& corrections_m, NoiseModel noise,
                            RobustKernel kernel = RobustKernel::none());
  /** Phase group with per-member wavelengths (FDMA): `refWavelength_m` the reference's,
   *  `otherWavelengths_m` one per other member (empty: all the reference's). Stored only when
   *  some differ (m doubles; nothing extra for a CDMA group). */
  DoubleDifferenceGroupEdge(PositionVertex* x, AmbiguityVertex* nRef, const std::vector<AmbiguityVertex*>& nOthers,
                            const std::vector<DoubleDifferenceRange>& ranges, double refWavelength_m,
                            const std::vector<double>& otherWavelengths_m, const Eigen::VectorXd& dd_m,
                            const Eigen::VectorXd& corrections_m, NoiseModel noise,
                            RobustKernel kernel = RobustKernel::none());
  DoubleDifferenceGroupEdge(PositionVertex* x, const std::vector<DoubleDifferenceRange>& ranges, const Eigen::VectorXd& dd_m,
                            const Eigen::VectorXd& corrections_m, NoiseModel noise,
                            RobustKernel kernel = RobustKernel::none());
  /** Positions the edge reads in place instead of copying them; they must outlive the edge and
   *  equal the ranges' (std::invalid_argument otherwise): `sats_m[0]` the reference satellite's,
   *  then one per DD, and the base's. The graph builder points them into the MeasurementStore's
   *  records, which the four groups of an epoch (two slots, phase and code) share: no copies, 24
   *  bytes per DD instead of 40 (a day of 1 Hz G,E L1+L2: ~3M DDs). */
  struct SharedPositions {
    const std::vector<const Eigen::Vector3d*>& sats_m;
    const Eigen::Vector3d& base_m;
  };
  /** The FDMA-capable phase group and the code group (nRef == nullptr, no ambiguities) with shared
   *  positions. */
  DoubleDifferenceGroupEdge(PositionVertex* x, AmbiguityVertex* nRef, const std::vector<AmbiguityVertex*>& nOthers,
                            const std::vector<DoubleDifferenceRange>& ranges, SharedPositions shared,
                            double refWavelength_m, const std::vector<double>& otherWavelengths_m,
                            const Eigen::VectorXd& dd_m, const Eigen::VectorXd& corrections_m, NoiseModel noise,
                            RobustKernel kernel = RobustKernel::none());
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return hasAmbiguities() ? "DoubleDifferencePhaseGroup" : "DoubleDifferenceCodeGroup"; }
  bool hasAmbiguities() const { return vertices().size() > 1; }
  /** Wavelength of the ambiguity of DD k's other satellite (phase groups) [m]. */
  double otherWavelength_m(int k) const { return otherWavelengths_m_ ? otherWavelengths_m_[std::size_t(k)] : wavelength_m_; }

 private:
  /** DD k: the other satellite of the range (not copied: see SharedPositions), |s_k - b|, and
   *  constant_k + corr_k - DD_k in one (24 bytes per DD: a day of 1 Hz G,E L1+L2 groups holds ~3M). */
  struct Member {
    const Eigen::Vector3d* sat_m;
    double satToBase_m, offset_m;
  };
  /** Members and positions from the ranges; `shared` null: copies of the positions in owned_. */
  void setMembers(const std::vector<DoubleDifferenceRange>& ranges, const Eigen::VectorXd& dd_m,
                  const Eigen::VectorXd& corrections_m, const SharedPositions* shared);
  void setWavelengths(double refWavelength_m, const std::vector<double>& otherWavelengths_m);
  const Eigen::Vector3d* refSat_m_ = nullptr;
  const Eigen::Vector3d* base_m_ = nullptr;
  double refSatToBase_m_ = 0.0;
  double wavelength_m_;  ///< the reference's (and every member's unless otherWavelengths_m_)
  std::unique_ptr<Member[]> members_;  ///< residualDimension() of them (no vector's capacity word)
  /** Without shared positions: the reference satellite's, the others', the base's (m + 2). */
  std::unique_ptr<Eigen::Vector3d[]> owned_;
  /** FDMA only: lambda_k per DD (nullptr: all lambda_ref; 8 bytes per edge instead of 8 per member). */
  std::unique_ptr<double[]> otherWavelengths_m_;
};

/** The phase form of DoubleDifferenceGroupEdge (name kept for its callers). */
class DoubleDifferencePhaseGroupEdge : public DoubleDifferenceGroupEdge {
 public:
  DoubleDifferencePhaseGroupEdge(PositionVertex* x, AmbiguityVertex* nRef, const std::vector<AmbiguityVertex*>& nOthers,
                                 std::vector<DoubleDifferenceRange> ranges, double wavelength_m,
                                 Eigen::VectorXd ddPhase_m, Eigen::VectorXd corrections_m,
                                 const Eigen::MatrixXd& covariance_m2, RobustKernel kernel = RobustKernel::none())
      : DoubleDifferenceGroupEdge(x, nRef, nOthers, std::move(ranges), wavelength_m, std::move(ddPhase_m),
                                  std::move(corrections_m), covariance_m2, kernel) {}
};

/** The code form of DoubleDifferenceGroupEdge. */
class DoubleDifferenceCodeGroupEdge : public DoubleDifferenceGroupEdge {
 public:
  DoubleDifferenceCodeGroupEdge(PositionVertex* x, std::vector<DoubleDifferenceRange> ranges, Eigen::VectorXd ddCode_m,
                                Eigen::VectorXd corrections_m, const Eigen::MatrixXd& covariance_m2,
                                RobustKernel kernel = RobustKernel::none())
      : DoubleDifferenceGroupEdge(x, std::move(ranges), std::move(ddCode_m), std::move(corrections_m), covariance_m2,
                                  kernel) {}
};

/** The between-system part of one epoch's SDs on one frequency slot, which the per-system DD
 *  groups drop: system means mu_S = sum_i w_i y_i / W_S (w = 1/sigma_i^2, W_S = sum w) of the SD
 *  residuals y_i = lambda_i N_i + rho(s_i, x) - rho(s_i, b) - sd_i, contrasted with the first
 *  system's:  r_j = mu_0 - mu_j + beta_j,  j = 1..k-1 [m].  The receiver clock cancels as in a DD;
 *  a system's weighted mean is uncorrelated with its DD contrasts, so with the groups this is the
 *  information of one DD set over all systems (a common reference), Sigma = diag(1/W_j) +
 *  1/W_0 1 1^T (NoiseModel::doubleDifference of the sigmas W^-1/2). beta_j: InterSystemBiasVertex
 *  (receiver inter-system bias; phase also the gauges' difference). A system with one satellite
 *  counts (no DD of its own): the lone satellite of a canyon still measures.
 *  Vertices: x, beta_1..beta_{k-1}, then (phase) one ambiguity per member in member order. */
class InterSystemDifferenceEdge : public Edge {
 public:
  struct Member {
    const Eigen::Vector3d* sat_m;  ///< read in place (the MeasurementStore's record)
    double satToBase_m;            ///< |s - b|
    double sd_m;                   ///< the SD residual at the base (as the DD groups' sd)
    double sigma_m;                ///< SD sigma
    double wavelength_m;           ///< phase: lambda_i (code: unused)
    int system;                    ///< 0 = the first system, 1..k-1 the others (their row + 1)
  };
  /** `members` sorted by system index, every system 0..k-1 (k >= 2) with at least one member;
   *  `ambiguities` empty (code) or one per member. */
  InterSystemDifferenceEdge(PositionVertex* x, const std::vector<InterSystemBiasVertex*>& biases,
                            const std::vector<AmbiguityVertex*>& ambiguities, const std::vector<Member>& members,
                            const Eigen::Vector3d* base_m, RobustKernel kernel = RobustKernel::none());
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "InterSystemDifference"; }
  bool hasAmbiguities() const { return vertices().size() > 1 + std::size_t(residualDimension()); }
  /** Per member (in member order) its SD residual less its system's bias, y_i - beta_S(i) (beta_0 =
   *  0), at the current values: up to a common clock-like mode, what the post-fit test examines. */
  void memberResiduals(std::vector<double>& out) const;
  /** The noise of the k - 1 contrasts from the members' sigmas (for tests and the builder). */
  static NoiseModel noiseOf(const std::vector<Member>& members, int numSystems);

 private:
  struct Term {
    const Eigen::Vector3d* sat_m;
    double satToBase_m, coefficient, wavelength_m;  ///< coefficient: +w/W_0 or -w/W_j
    int row;                                        ///< -1: every row (the first system)
  };
  std::unique_ptr<Term[]> terms_;
  std::unique_ptr<double[]> sd_m_;  ///< per member (memberResiduals)
  std::size_t numTerms_ = 0;
  std::unique_ptr<double[]> offset_m_;  ///< per row: -sum c_i sd_i
  const Eigen::Vector3d* base_m_;
};

/** Rover displacement between two epochs dt apart from between-satellite differences of the
 *  rover's Doppler range rates (the receiver clock drift cancels):  r_k = u_k (x1 - x0) / dt - z_k
 *  with u_k = -(e_k - e_ref)^T (unit LOS receiver -> satellite, at the interval's midpoint) and
 *  z_k = the mean over both epochs of (rdot_k - rdot_ref), rdot = -lambda D - e.v_s + c dts_dot
 *  - Sagnac rate = -e.v_r + c dtr_dot [m/s]. The chord (x1 - x0)/dt equals the mean velocity to
 *  O(jerk dt^2 / 12). Full covariance of the m differences. */
class DopplerDisplacementGroupEdge : public Edge {
 public:
  DopplerDisplacementGroupEdge(PositionVertex* x0, PositionVertex* x1, double dt_s, Eigen::MatrixXd losDifferences,
                               Eigen::VectorXd rangeRateDifferences_mps, const Eigen::MatrixXd& covariance_m2ps2,
                               RobustKernel kernel = RobustKernel::none());
  /** The same with the noise model given (NoiseModel::doubleDifference of the per-satellite sigmas). */
  DopplerDisplacementGroupEdge(PositionVertex* x0, PositionVertex* x1, double dt_s, Eigen::MatrixXd losDifferences,
                               Eigen::VectorXd rangeRateDifferences_mps, NoiseModel noise,
                               RobustKernel kernel = RobustKernel::none());
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "DopplerDisplacementGroup"; }

 private:
  double dt_s_;
  Eigen::MatrixXd u_;  // m x 3, rows u_k
  Eigen::VectorXd z_mps_;
};

/** White-jerk motion over four consecutive positions (measured lesson 2): the jerk estimate
 *  j = 6 f[t0,t1,t2,t3] (third divided difference; = Delta^3 x / dt^3 for equal spacing),
 *  rotated to local ENU, r = R_enu j. For a white-jerk process of PSD q, Var(Delta^3 x) =
 *  q dt^5 * 11/20 (the squared norm of the quadratic B-spline), so sigma_j = sqrt(q 11/20 / dt)
 *  with dt the mean spacing; horizontal and vertical sqrt-PSDs are separate. The MA(2)
 *  correlation between overlapping triples is neglected. */
class WhiteJerkEdge : public Edge {
 public:
  WhiteJerkEdge(PositionVertex* x0, PositionVertex* x1, PositionVertex* x2, PositionVertex* x3,
                const Eigen::Vector4d& times_s, const Eigen::Matrix3d& ecefToEnu,
                double horizontalSqrtPsd, double verticalSqrtPsd);
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "WhiteJerk"; }

 private:
  Eigen::Matrix3d ecefToEnu_;
  Eigen::Vector4d coefficients_;  // 6 / prod_{k != i} (t_i - t_k)
};

/** One-sided "no reversing" on a displacement: r = min(0, u^T (x_1 - x_0)) [m] for a unit direction
 *  of travel u (ECEF): zero while the rover moves along u or stands, the backward component
 *  otherwise. A car does not reverse through an outage; a smooth bridge between a stop and a start
 *  does (GssmOptions::noReverseSigma_m). */
class NoReverseEdge : public Edge {
 public:
  NoReverseEdge(PositionVertex* x0, PositionVertex* x1, const Eigen::Vector3d& direction, double sigma_m);
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "NoReverse"; }

 private:
  Eigen::Vector3d direction_;
};

/** Constant velocity (white acceleration of PSD q [m^2/s^3] per axis) between (x_k, v_k) and
 *  (x_{k+1}, v_{k+1}) dt apart: r = [x_{k+1} - x_k - dt v_k ; v_{k+1} - v_k] with the exact
 *  discrete process covariance q [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I] (full 6x6 noise model). */
class ConstantVelocityEdge : public Edge {
 public:
  ConstantVelocityEdge(PositionVertex* x0, VelocityVertex* v0, PositionVertex* x1, VelocityVertex* v1,
                       double dt_s, double accelerationPsd_m2ps3);
  void evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const override;
  const char* typeName() const override { return "ConstantVelocity"; }

 private:
  double dt_s_;
};

}  // namespace gss::graph
