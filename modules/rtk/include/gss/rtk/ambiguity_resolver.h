#pragma once
/** @file ambiguity_resolver.h
 *  Integer AR on the float filter state. The DD ambiguities a_j = B_j - B_ref(j) are formed from
 *  the single-difference bias states of one system and slot against the highest-elevation eligible
 *  satellite (the transformation T has one +1 and one -1 per row, so Q_a = T P_bb T^T is formed
 *  from P's entries directly). LAMBDA gives the best and second-best integer vectors; the fix is
 *  accepted when ratio = s2/s1 >= threshold. Partial AR: when validation fails, the lowest-elevation
 *  satellite (all its slots) is dropped and the search repeated. The fixed position conditions the
 *  float position on the integers: x_fix = x - P_xa Q_a^-1 (a - a_int), P_fix = P_xx - P_xa Q_a^-1 P_ax. */
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/satellite.h"
#include "gss/rtk/lambda.h"
#include "gss/rtk/rtk_options.h"

namespace gss::rtk {

/** An SD bias state offered to AR. */
struct ArCandidate {
  gnss::SatId sat;
  uint8_t slot = 0;
  int stateIndex = 0;
  double el_rad = 0;
  uint32_t arcId = 0;
  /** The arc is younger than RtkOptions::arSmallSetMinLock_s: it may not take part in a set with
   *  fewer than arMinDdSatellites DD satellites. */
  bool young = false;
};

/** One DD ambiguity: stateIndex(sat) - stateIndex(ref). */
struct DdAmbiguity {
  int sat = 0, ref = 0;  ///< indices into the candidate list
};

struct ArResult {
  bool fixed = false;
  double ratio = 0;
  double successRate = 0;  ///< bootstrapped, of the last tried set
  int attempts = 0;
  int excludedSatellites = 0;             ///< dropped by partial AR for the accepted fix
  int residualExclusions = 0;             ///< of those, named by the FixValidator
  std::vector<DdAmbiguity> ambiguities;   ///< those fixed (when fixed), else the last tried
  Eigen::VectorXd integers;               ///< fixed values [cycles]
  Eigen::VectorXd floatValues;            ///< float DD values of the same ambiguities
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();
};

/** Tests an integer set that passed the ratio and success-rate tests on the epoch's measurements
 *  (RTKLIB's valpos on the fixed state). */
class FixValidator {
 public:
  virtual ~FixValidator() = default;
  /** dxFixed: the fixed state minus the float state, every entry (x_fix = x - P_xa Q_a^-1 (a - a_int)).
   *  Returns false when the fix contradicts a measurement and names the satellite to leave out. */
  virtual bool acceptFix(const Eigen::Ref<const Eigen::VectorXd>& dxFixed, gnss::SatId& offender) = 0;
};

class AmbiguityResolver {
 public:
  explicit AmbiguityResolver(const RtkOptions& opt) : opt_(opt) {}
  /** Tries AR on the active state (x, P, the first 3 entries are the position). A set the
   *  validator rejects is retried without the satellite it names (partial AR, counted in
   *  maxPartialExclusions) before the elevation-order exclusions go on. */
  const ArResult& resolve(const std::vector<ArCandidate>& cands, const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::MatrixXd>& P, FixValidator* validator = nullptr);
  const ArResult& result() const { return res_; }

  /** DD ambiguities against the highest-elevation candidate per (system, slot), skipping excluded
   *  satellites. Public for tests. */
  static void formAmbiguities(const std::vector<ArCandidate>& cands, const std::vector<gnss::SatId>& excluded,
                              std::vector<DdAmbiguity>& out);

 private:
  enum class Outcome { Fixed, NotValidated, ResidualRejected };
  Outcome attempt(const std::vector<ArCandidate>& cands, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::MatrixXd>& P, FixValidator* validator);
  bool isExcluded(gnss::SatId s) const;
  /** Distinct satellites of amb_ (the references not counted). */
  int ddSatellites(const std::vector<ArCandidate>& cands) const;

  RtkOptions opt_;
  LambdaSolver lambda_;
  ArResult res_;
  std::vector<gnss::SatId> excluded_;
  std::vector<DdAmbiguity> amb_;
  std::vector<std::pair<double, gnss::SatId>> order_;  // partial AR: satellites by elevation
  Eigen::VectorXd a_;
  Eigen::VectorXd dxFixed_;
  gnss::SatId offender_;
  Eigen::MatrixXd Qa_, Pxa_;  ///< Pxa_: every state against the ambiguities (n x n_a)
};

}  // namespace gss::rtk
