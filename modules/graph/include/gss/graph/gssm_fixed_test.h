#pragma once
/** @file gssm_fixed_test.h
 *  The last gate of an epoch's Q=1 label: the post-fit residuals of its fixed phase DDs must agree
 *  with one another. An epoch at the edge of a fixed stretch, or with an NLOS signal on a fixed
 *  arc, can sit 10-15 cm off (pulled by its floating neighbours through the motion model, or by
 *  the biased phase) while it still has enough fixed DDs; its fixed DDs then disagree.
 *
 *  Statistic, per epoch over its phase groups g and their fixed members k (DD with the reference
 *  fixed): chi2 = sum_g r_g^T C_g^-1 r_g, C_g = diag(sigma_k^2) + sigma_ref^2 1 1^T (eq. 8's
 *  D R_sd D^T restricted to the fixed members, inverted by Sherman-Morrison), dof = their number.
 *  The test is chi2 / s <= chi2_p(dof), with s >= 1 the session's level: the median over the
 *  tested epochs of chi2 / median(chi2_dof), so that a receiver whose phase is noisier than its
 *  sigma model (real multipath) is not labelled float throughout, while one isolated bad epoch is. */
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "gss/gnss/chi_square.h"
#include "gss/graph/gssm_builder.h"
#include "gss/graph/gssm_options.h"

namespace gss::graph {

/** The Q=1 rules before the residual test, shared by gss and gss-window: fixed DDs to >=
 *  minFixedDds satellites, >= minFixedDdFraction of the epoch's phase DDs, a validated arc
 *  (ratio < 1e9), and a 3-D marginal sigma below maxPositionSigma_m (gss: maxFixedPositionSigma_m,
 *  gss-window: windowMaxFixedPositionSigma_m). */
inline bool meetsFixedLabelRules(const GssmOptions& o, double maxPositionSigma_m, std::size_t fixedSatellites,
                                 int fixedDds, int phaseDds, float ratio, const Eigen::Matrix3d& covariance_m2) {
  return int(fixedSatellites) >= o.minFixedDds && ratio < 1e9f && fixedDds >= o.minFixedDdFraction * phaseDds &&
         std::sqrt(std::max(0.0, covariance_m2.trace())) < maxPositionSigma_m;
}

/** gss's last label rule (GssmOptions::fixedMinRun): of the consecutive positions that pass every
 *  other rule (`passes`), only the runs at least minRun long keep Q=1. A lone passing epoch between
 *  float ones shares their bent trajectory: over 76 float-heavy runs (2026-12-25) 42 % of the lone
 *  ones were more than 3 cm off, against 2.3 % in runs of 6 or more. */
std::vector<char> runsOfAtLeast(const std::vector<char>& passes, std::size_t minRun);

/** chi2 and dof of one epoch's fixed DDs (see the file comment). */
struct FixedDdResiduals {
  double chiSquare = 0;
  int count = 0;
  /** Adds group `grp`'s members k >= 1 whose DD with the reference is fixed (fixedDd(k)), at
   *  the graph's current values. `residual`: scratch. */
  template <class FixedDd>
  void add(const GssmGraph& g, const GssmGroup& grp, FixedDd fixedDd, Eigen::VectorXd& residual);
};

/** The test at one probability, with the session level from the epochs observed so far (a
 *  histogram of log10(chi2 / median(chi2_dof)): flat memory for the sliding window). */
class FixedDdTest {
 public:
  /** p = 0: every epoch passes. */
  explicit FixedDdTest(double p) : limits_(p), medians_(0.5) {}
  bool enabled() const { return limits_.probability() > 0; }
  /** Records an epoch for the session level. */
  void observe(const FixedDdResiduals& r);
  /** The session level s >= 1 (1 until kMinObserved epochs are seen). */
  double level() const;
  bool passes(const FixedDdResiduals& r);

  static constexpr int kMinObserved = 20;

 private:
  static constexpr int kBins = 240;                 // log10 in [-6, 6), 0.05 per bin
  static constexpr double kLogMin = -6, kBinWidth = 0.05;
  gnss::ChiSquareLimits limits_, medians_;
  std::array<uint32_t, kBins> histogram_{};
  uint32_t observed_ = 0;
};

template <class FixedDd>
void FixedDdResiduals::add(const GssmGraph& g, const GssmGroup& grp, FixedDd fixedDd, Eigen::VectorXd& residual) {
  if (grp.numMembers < 2 || !grp.edge) return;
  residual.resize(Eigen::Index(grp.numMembers) - 1);
  grp.edge->evaluateError(residual, nullptr);  // r_k = e_k - e_ref
  const double refVar = g.members[grp.firstMember].sigma_m * g.members[grp.firstMember].sigma_m;
  double srr = 0, sr = 0, s1 = 0;
  for (std::size_t k = 1; k < grp.numMembers; ++k) {
    if (!fixedDd(k)) continue;
    const double sigma = g.members[grp.firstMember + k].sigma_m, w = 1.0 / (sigma * sigma);
    const double r = residual(Eigen::Index(k) - 1);
    srr += w * r * r;
    sr += w * r;
    s1 += w;
    ++count;
  }
  chiSquare += srr - refVar * sr * sr / (1.0 + refVar * s1);
}

}  // namespace gss::graph
