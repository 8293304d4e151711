#pragma once
/** @file filter_trajectory.h
 *  What one filter pass hands on (to the FBKF combination and the graph stage), compact enough for
 *  24 h at 1 Hz: per epoch the float and fixed positions with their 3x3 covariances (6 floats
 *  each), the ratio and counts; sparse flat lists of the double differences used (with pre- and
 *  post-fit residuals), of the validated integer DD ambiguities, and of the SD bias states, as
 *  much of them as the TrajectoryDetail asks for; and the arc table of the session. No full
 *  covariance is stored. */
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/satellite.h"
#include "gss/gnss/time.h"
#include "gss/rtk/slip_detector.h"

namespace gss::rtk {

enum class EpochStatus : uint8_t { None = 0, Float = 2, Fixed = 1 };  ///< values as the .pos Q column

/** What a filter pass keeps besides the per-epoch summary (positions, covariances, ratio, counts).
 *  Graph is what the GSSM builder reads, and stays small for 24 h at 1 Hz: per epoch only the DDs
 *  the innovation gate rejected (phase and code, not Doppler), no fixes, and instead of per-epoch
 *  bias states one record per arc, its most converged state (smallest sigma, first on ties); the
 *  epochs' bias ranges are then empty. Full keeps every DD, fix and bias of every epoch. */
enum class TrajectoryDetail : uint8_t { Summary, Graph, Full };

/** One double difference used in an update (sat minus ref, one slot, phase or code). */
struct DdRecord {
  gnss::SatId sat, ref;
  uint8_t slot = 0;
  bool phase = true;
  bool doppler = false;    ///< a between-satellite rover Doppler row (phase false)
  bool rejected = false;   ///< failed the innovation gate
  float innovation_m = 0;  ///< pre-fit
  float residual_m = 0;    ///< post-fit (0 when rejected)
  /** DD sigma: sqrt of the R diagonal the update used (after adaptive weights and Huber
   *  inflation); for a rejected DD the model sigma sqrt(var_sd(sat) + var_sd(ref)). */
  float sigma_m = 0;
};

/** A validated integer DD ambiguity N_sat - N_ref [cycles] of one slot, with the arcs it ties. */
struct FixedAmbiguity {
  gnss::SatId sat, ref;
  uint8_t slot = 0;
  int32_t value_cyc = 0;
  uint32_t arcId = 0, refArcId = 0;
};

/** Float SD bias state of one arc at an epoch. */
struct BiasRecord {
  uint32_t arcId = 0;
  double value_cyc = 0;
  float std_cyc = 0;
};

/** Per arc id the most converged SD bias offered so far (smallest sigma, the first of equals): the
 *  graph's start value of an arc. 12 bytes per arc id. Fed with a whole pass's records it is the
 *  pass's most converged state of each arc; fed epoch by epoch (streaming) the best one so far. */
class ArcStartValues {
 public:
  void offer(const BiasRecord& b);
  /** NaN when nothing was offered for the arc. */
  double value_cyc(uint32_t arcId) const;

 private:
  std::vector<double> value_cyc_;
  std::vector<float> std_cyc_;
};

/** Symmetric 3x3 packed as xx yy zz xy yz zx. */
using PackedCov = float[6];
void packCovariance(const Eigen::Matrix3d& c, PackedCov out);
Eigen::Matrix3d unpackCovariance(const PackedCov c);

struct TrajectoryEpoch {
  gnss::GpsTime time;  ///< solution time (rover tag - receiver clock)
  uint32_t storeEpoch = 0;  ///< index into the MeasurementStore
  EpochStatus status = EpochStatus::None;
  uint8_t numSats = 0, numFixedAmb = 0;
  uint8_t phaseDds = 0;  ///< phase DD rows the update formed, the gated ones included (255 at most)
  /** The pass had a velocity state (kinematic dynamics): floatVel_mps and the velocity blocks of
   *  the float covariance are set (the FBKF then combines position and velocity together). */
  bool hasVelocity = false;
  float ratio = 0;
  double floatPos_m[3] = {0, 0, 0};
  PackedCov floatCov_m2 = {0, 0, 0, 0, 0, 0};
  float floatVel_mps[3] = {0, 0, 0};           ///< float velocity (ECEF)
  PackedCov floatVelCov_m2ps2 = {0, 0, 0, 0, 0, 0};
  float floatPosVelCov_m2ps[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  ///< Cov(position_i, velocity_j), row-major
  double fixedPos_m[3] = {0, 0, 0};
  PackedCov fixedCov_m2 = {0, 0, 0, 0, 0, 0};
  uint32_t firstDd = 0, firstFix = 0, firstBias = 0;
  uint16_t numDd = 0, numFix = 0, numBias = 0;

  Eigen::Vector3d floatPosition() const { return {floatPos_m[0], floatPos_m[1], floatPos_m[2]}; }
  Eigen::Vector3d fixedPosition() const { return {fixedPos_m[0], fixedPos_m[1], fixedPos_m[2]}; }
  /** Fixed position when fixed, else float. */
  Eigen::Vector3d bestPosition() const { return status == EpochStatus::Fixed ? fixedPosition() : floatPosition(); }
  Eigen::Matrix3d bestCovariance() const {
    return unpackCovariance(status == EpochStatus::Fixed ? fixedCov_m2 : floatCov_m2);
  }
  /** Float position and velocity [m, m/s] and their 6x6 covariance (hasVelocity only). */
  Eigen::Matrix<double, 6, 1> floatState() const;
  Eigen::Matrix<double, 6, 6> floatStateCovariance() const;
  /** Stores the float state and covariance of a pass with a velocity state (sets hasVelocity). */
  void setFloatVelocity(const Eigen::Vector3d& velocity_mps, const Eigen::Matrix3d& velocityCov_m2ps2,
                        const Eigen::Matrix3d& positionVelocityCov_m2ps);
};

class FilterTrajectory {
 public:
  bool backward = false;
  std::vector<TrajectoryEpoch> epochs;  ///< in processing order
  std::vector<DdRecord> dds;
  std::vector<FixedAmbiguity> fixes;
  std::vector<BiasRecord> biases;       ///< per epoch (Full) or one per arc (Graph)
  std::vector<ArcInfo> arcs;            ///< the session's arcs (index = arc id - 1)

  void reserve(std::size_t numEpochs, std::size_t ddPerEpoch = 60);
  std::size_t bytesUsed() const;
  /** Fraction of epochs with status Fixed among those with a solution. */
  double fixRate() const;
  /** Epochs [begin, end) with their DD and fix records (ranges re-based); the bias records and the
   *  arc table whole (Graph detail keeps one bias record per arc, referenced by no epoch). */
  FilterTrajectory slice(std::size_t begin, std::size_t end) const;
};

}  // namespace gss::rtk
