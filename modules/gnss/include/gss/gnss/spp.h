#pragma once
/** @file spp.h
 *  Single point positioning: weighted least squares on single-frequency code (GPS L1 C/A,
 *  Galileo E1, GLONASS G1, BeiDou B1I, QZSS L1) with broadcast group delays, Klobuchar ionosphere
 *  and Saastamoinen troposphere, one receiver clock per satellite system, a chi-square residual test
 *  and RAIM fault exclusion. The weighting follows RTKLIB's SPP so that results agree with
 *  `rnx2rtkp -p 0`:
 *    sigma^2 = s_sys^2 (a^2 + b^2 / sin^p(el)) + sigma_eph^2 + sigma_codebias^2 + sigma_iono^2 + sigma_trop^2
 *  with s_GLONASS = 1.5 (1 otherwise), p = 1 as in RTKLIB 2.4.3 (p = 2 is the textbook form),
 *  sigma_eph from the broadcast URA/SISA, sigma_codebias = 0.3 m, sigma_iono = 0.5 * Klobuchar delay,
 *  sigma_trop = 0.3 m / (sin el + 0.1). */
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/atmosphere.h"
#include "gss/gnss/chi_square.h"
#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/observation.h"

namespace gss::gnss {

enum class SppStatus : uint8_t {
  Ok = 0,
  TooFewSatellites,    ///< fewer usable satellites than unknowns (3 + number of clocks)
  SingularGeometry,    ///< normal matrix not positive definite, or GDOP above the limit
  NotConverged,        ///< the iteration did not settle within maxIterations
  FailedResidualTest,  ///< chi-square test failed and exclusion could not repair it
  NoRedundancy,        ///< fewer redundant measurements than minRedundancy: nothing can check it
};
const char* toString(SppStatus s);

/** Options of the SPP estimator (all with the RTKLIB-compatible defaults). */
struct SppOptions {
  double elevationMask_rad = 15.0 * kDegToRad;
  SystemMask systems = systemBit(GnssSystem::GPS) | systemBit(GnssSystem::GLONASS) | systemBit(GnssSystem::Galileo) |
                       systemBit(GnssSystem::BeiDou) | systemBit(GnssSystem::QZSS);
  double errorA_m = 0.3;             ///< elevation-independent code sigma term a
  double errorB_m = 0.3;             ///< elevation-dependent code sigma term b
  int elevationWeightPower = 1;      ///< p in b^2 / sin^p(el): 1 (RTKLIB 2.4.3) or 2
  double glonassErrorFactor = 1.5;   ///< s_sys for GLONASS (FDMA inter-channel biases)
  double codeBiasStd_m = 0.3;        ///< uncorrected code bias sigma
  double glonassEphemerisStd_m = 5.0;  ///< broadcast GLONASS orbit+clock sigma (no URA in RINEX)
  bool useIonosphere = true;         ///< Klobuchar (else no correction, 5 m sigma)
  bool useTroposphere = true;        ///< Saastamoinen (else no correction, 3 m sigma)
  bool useBeidouKlobuchar = true;    ///< BeiDou's own Klobuchar for BeiDou, when broadcast
  bool qzssSharesGpsClock = true;    ///< QZSS L1 C/A is GPS-interoperable: no separate clock
  int maxIterations = 10;
  double convergence_m = 1e-4;       ///< |dx| below this ends the iteration
  double maxGdop = 30.0;
  double chiSquareFalseAlarm = 1e-3; ///< false-alarm probability of the residual test
  bool residualTest = true;
  int maxExclusions = 3;             ///< RAIM-FDE: satellites excluded at most (0 disables)
  /** Fewest redundant measurements (satellites minus unknowns) of an accepted solution. With none
   *  the residual test cannot see a blunder: in canyons (severe preset, 5 G+E satellites for 5
   *  unknowns) such solutions were up to 72 km off. RTKLIB accepts them (0). */
  int minRedundancy = 1;
  SatelliteSet excludedSatellites;   ///< never used (RTKLIB pos1-exclsats)
};

/** One single-frequency pseudorange made ready for the estimator (satellite state at transmission). */
struct SppMeasurement {
  SatId sat;
  char band = '1';
  double pseudorange_m = 0;    ///< measured code
  double freq_Hz = 0;
  Eigen::Vector3d satPos_m = Eigen::Vector3d::Zero();  ///< ECEF at transmission time (frame of tx)
  double satClock_s = 0;       ///< clock bias incl. relativity and the broadcast group delay of the code
  double ephemerisVariance_m2 = 0;
};

/** Per-satellite outcome: geometry at the solution and the last pre-fit residual. */
struct SppSatelliteResult {
  SatId sat;
  bool used = false;
  bool excluded = false;      ///< removed by RAIM-FDE
  double az_rad = 0, el_rad = 0;
  double residual_m = 0;      ///< measured - modelled range at the final iterate
  double sigma_m = 0;
};

struct Dops {
  double gdop = 0, pdop = 0, hdop = 0, vdop = 0;
};

struct SppSolution {
  SppStatus status = SppStatus::TooFewSatellites;
  GpsTime time;  ///< the epoch's receiver time tag
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();  ///< ECEF position covariance
  /** Receiver clock bias [m] of each system that had satellites (QZSS shares GPS when configured). */
  std::array<double, kNumSystems> clockBias_m{};
  std::array<bool, kNumSystems> hasClock{};
  Dops dops;
  int numSatellites = 0;  ///< used in the solution
  int iterations = 0;
  double chiSquare = 0;   ///< weighted residual square sum
  int degreesOfFreedom = 0;
  std::vector<SppSatelliteResult> satellites;  ///< one per measurement offered
  std::vector<SatId> excludedSatellites;
  bool ok() const { return status == SppStatus::Ok; }
};

/** Picks the single-frequency code of a satellite: per system, the first signal present in the
 *  epoch from the priority list (GPS C1C C1P C1Y C1W C1M C1N C1S C1L; GLONASS C1P C1C; Galileo
 *  C1C C1A C1B C1X C1Z; QZSS C1C C1S C1L C1X C1Z; BeiDou C2I C2Q C2X). nullptr if none. */
const SignalObservation* selectSppSignal(const ObservationEpoch& epoch, const SatelliteObservation& sat);

/** Broadcast ephemeris variance [m^2]: GPS/QZSS/BeiDou accuracy rounded up to the next URA
 *  index value (IS-GPS-200 20.3.3.3.1.3), Galileo SISA as given, GLONASS a fixed sigma. */
double ephemerisVariance_m2(GnssSystem sys, double accuracy_m, double glonassStd_m = 5.0);

/** The estimator. Keeps its buffers between epochs (no per-epoch allocation once warmed up). */
class SppSolver {
 public:
  explicit SppSolver(SppOptions options = {});
  const SppOptions& options() const { return opt_; }

  /** Solves one epoch: selects codes, computes the satellite states from `eph`, and estimates the
   *  position starting from `initial_m` (use (0,0,0) when unknown). */
  const SppSolution& solve(const ObservationEpoch& epoch, const EphemerisStore& eph, const Eigen::Vector3d& initial_m);
  /** Estimates from prepared measurements (used by solve(); also for callers with their own
   *  satellite states). */
  const SppSolution& solve(const GpsTime& time, const std::vector<SppMeasurement>& meas,
                           const BroadcastIonosphere& iono, const Eigen::Vector3d& initial_m);
  const SppSolution& solution() const { return sol_; }
  /** Measurements prepared by the last solve(epoch, ...). */
  const std::vector<SppMeasurement>& measurements() const { return meas_; }

 private:
  /** One used measurement of the current iteration. */
  struct Row {
    int meas = 0;              // index into the measurement list
    int group = 0;             // clock group (system index)
    Eigen::Vector3d los = Eigen::Vector3d::Zero();  // unit vector receiver -> satellite
    double residual_m = 0, sigma_m = 0;
  };
  int clockGroup(GnssSystem sys) const;
  void estimate(const GpsTime& time, const std::vector<SppMeasurement>& meas, const BroadcastIonosphere& iono,
                const Eigen::Vector3d& initial_m, SppSolution& out);
  int buildRows(const GpsTime& time, const std::vector<SppMeasurement>& meas, const BroadcastIonosphere& iono,
                const Eigen::Vector3d& rx, const std::array<double, kNumSystems>& clk, SppSolution& out);
  void validate(SppSolution& out);
  void computeDops(SppSolution& out) const;
  void runFaultExclusion(const GpsTime& time, const std::vector<SppMeasurement>& meas, const BroadcastIonosphere& iono,
                         const Eigen::Vector3d& initial_m);

  SppOptions opt_;
  SppSolution sol_, trial_, best_;
  std::vector<SppMeasurement> meas_;
  std::vector<char> excluded_;  // per measurement, for RAIM trials
  std::vector<SatId> excludedSats_;
  std::vector<Row> rows_;
  ChiSquareLimits chiSquareLimits_;
  BroadcastIonosphere iono_;
};

}  // namespace gss::gnss
