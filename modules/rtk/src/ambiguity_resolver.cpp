#include "gss/rtk/ambiguity_resolver.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace gss::rtk {

void AmbiguityResolver::formAmbiguities(const std::vector<ArCandidate>& cands, const std::vector<gnss::SatId>& excluded,
                                        std::vector<DdAmbiguity>& out) {
  out.clear();
  auto isExcluded = [&](gnss::SatId s) { return std::find(excluded.begin(), excluded.end(), s) != excluded.end(); };
  for (std::size_t i = 0; i < cands.size(); ++i) {
    const ArCandidate& c = cands[i];
    if (isExcluded(c.sat)) continue;
    // Reference of c's group: the highest elevation (ties: lower index) among the non-excluded.
    int ref = -1;
    for (std::size_t j = 0; j < cands.size(); ++j) {
      const ArCandidate& r = cands[j];
      if (r.sat.sys != c.sat.sys || r.slot != c.slot || isExcluded(r.sat)) continue;
      if (ref < 0 || r.el_rad > cands[std::size_t(ref)].el_rad) ref = int(j);
    }
    if (ref >= 0 && ref != int(i)) out.push_back({int(i), ref});
  }
}

bool AmbiguityResolver::attempt(const std::vector<ArCandidate>& cands, const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::MatrixXd>& P) {
  formAmbiguities(cands, excluded_, amb_);
  const int na = int(amb_.size());
  if (na < opt_.minAmbiguities) return false;
  ++res_.attempts;
  a_.resize(na);
  Qa_.resize(na, na);
  Pxa_.resize(3, na);
  for (int j = 0; j < na; ++j) {
    const int sj = cands[std::size_t(amb_[std::size_t(j)].sat)].stateIndex;
    const int rj = cands[std::size_t(amb_[std::size_t(j)].ref)].stateIndex;
    a_[j] = x[sj] - x[rj];
    for (int k = 0; k <= j; ++k) {
      const int sk = cands[std::size_t(amb_[std::size_t(k)].sat)].stateIndex;
      const int rk = cands[std::size_t(amb_[std::size_t(k)].ref)].stateIndex;
      Qa_(j, k) = Qa_(k, j) = P(sj, sk) - P(sj, rk) - P(rj, sk) + P(rj, rk);
    }
    Pxa_.col(j) = P.block(0, sj, 3, 1) - P.block(0, rj, 3, 1);
  }
  const IntegerSolution sol = lambda_.solve(a_, Qa_, 2);
  if (!sol.ok) return false;
  res_.ratio = sol.ratio();
  res_.ambiguities = amb_;
  res_.successRate = sol.bootstrapSuccessRate;
  if (res_.ratio < opt_.ratioThreshold) return false;
  if (opt_.arChiSquareZ > 0) {
    // Wilson-Hilferty: chi2_n quantile ~ n (1 - 2/(9n) + z sqrt(2/(9n)))^3.
    const double k = 2.0 / (9.0 * na), q = na * std::pow(1.0 - k + opt_.arChiSquareZ * std::sqrt(k), 3);
    if (sol.bestSquaredNorm > q) return false;
  }
  if (sol.bootstrapSuccessRate < opt_.minSuccessRate && res_.ratio < opt_.ratioOverridingSuccessRate) return false;
  const Eigen::LLT<Eigen::MatrixXd> llt(Qa_);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd d = llt.solve(a_ - sol.best);
  const Eigen::Vector3d shift = -(Pxa_ * d);
  if (opt_.arMaxShiftChi2 > 0) {
    const Eigen::LLT<Eigen::Matrix3d> prr(P.topLeftCorner<3, 3>());
    if (prr.info() != Eigen::Success || shift.dot(prr.solve(shift)) > opt_.arMaxShiftChi2) return false;
  }
  res_.position_m = x.head<3>() + shift;
  res_.covariance_m2 = P.topLeftCorner<3, 3>() - Pxa_ * llt.solve(Pxa_.transpose());
  res_.integers = sol.best;
  res_.floatValues = a_;
  res_.fixed = true;
  res_.excludedSatellites = int(excluded_.size());
  return true;
}

const ArResult& AmbiguityResolver::resolve(const std::vector<ArCandidate>& cands,
                                           const Eigen::Ref<const Eigen::VectorXd>& x,
                                           const Eigen::Ref<const Eigen::MatrixXd>& P) {
  res_.fixed = false;
  res_.ratio = 0;
  res_.attempts = 0;
  res_.excludedSatellites = 0;
  res_.ambiguities.clear();
  excluded_.clear();
  if (attempt(cands, x, P)) return res_;
  if (!opt_.partialAr) return res_;
  // Satellites by ascending elevation (each once).
  std::vector<std::pair<double, gnss::SatId>>& order = order_;
  order.clear();
  for (const ArCandidate& c : cands) {
    bool seen = false;
    for (auto& o : order)
      if (o.second == c.sat) seen = true;
    if (!seen) order.emplace_back(c.el_rad, c.sat);
  }
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const double firstRatio = res_.ratio;
  for (int k = 0; k < opt_.maxPartialExclusions && k < int(order.size()); ++k) {
    excluded_.push_back(order[std::size_t(k)].second);
    if (attempt(cands, x, P)) return res_;
  }
  res_.ratio = std::max(res_.ratio, firstRatio);
  return res_;
}

}  // namespace gss::rtk
