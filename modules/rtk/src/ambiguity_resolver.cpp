#include "gss/rtk/ambiguity_resolver.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace gss::rtk {
namespace {
bool contains(const std::vector<gnss::SatId>& sats, gnss::SatId s) { return std::find(sats.begin(), sats.end(), s) != sats.end(); }
}  // namespace

void AmbiguityResolver::formAmbiguities(const std::vector<ArCandidate>& cands, const std::vector<gnss::SatId>& excluded,
                                        std::vector<DdAmbiguity>& out) {
  out.clear();
  auto isExcluded = [&](gnss::SatId s) { return contains(excluded, s); };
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

bool AmbiguityResolver::isExcluded(gnss::SatId s) const { return contains(excluded_, s); }

int AmbiguityResolver::ddSatellites(const std::vector<ArCandidate>& cands) const {
  int n = 0;
  for (std::size_t j = 0; j < amb_.size(); ++j) {
    bool first = true;
    for (std::size_t k = 0; k < j && first; ++k) first = !(cands[std::size_t(amb_[k].sat)].sat == cands[std::size_t(amb_[j].sat)].sat);
    n += first;
  }
  return n;
}

AmbiguityResolver::Outcome AmbiguityResolver::attempt(const std::vector<ArCandidate>& cands,
                                                      const Eigen::Ref<const Eigen::VectorXd>& x,
                                                      const Eigen::Ref<const Eigen::MatrixXd>& P,
                                                      FixValidator* validator) {
  constexpr Outcome kNo = Outcome::NotValidated;
  formAmbiguities(cands, excluded_, amb_);
  const int na = int(amb_.size()), n = int(x.size());
  if (na < opt_.minAmbiguities) return kNo;
  if (ddSatellites(cands) < opt_.arMinDdSatellites)
    for (const DdAmbiguity& d : amb_)
      if (cands[std::size_t(d.sat)].young || cands[std::size_t(d.ref)].young) return kNo;
  ++res_.attempts;
  a_.resize(na);
  Qa_.resize(na, na);
  Pxa_.resize(n, na);
  for (int j = 0; j < na; ++j) {
    const int sj = cands[std::size_t(amb_[std::size_t(j)].sat)].stateIndex;
    const int rj = cands[std::size_t(amb_[std::size_t(j)].ref)].stateIndex;
    a_[j] = x[sj] - x[rj];
    for (int k = 0; k <= j; ++k) {
      const int sk = cands[std::size_t(amb_[std::size_t(k)].sat)].stateIndex;
      const int rk = cands[std::size_t(amb_[std::size_t(k)].ref)].stateIndex;
      Qa_(j, k) = Qa_(k, j) = P(sj, sk) - P(sj, rk) - P(rj, sk) + P(rj, rk);
    }
    Pxa_.col(j) = P.col(sj) - P.col(rj);
  }
  const IntegerSolution sol = lambda_.solve(a_, Qa_, 2);
  if (!sol.ok) return kNo;
  res_.ratio = sol.ratio();
  res_.ambiguities = amb_;
  res_.successRate = sol.bootstrapSuccessRate;
  if (res_.ratio < opt_.ratioThreshold) return kNo;
  if (opt_.arChiSquareZ > 0) {
    // Wilson-Hilferty: chi2_n quantile ~ n (1 - 2/(9n) + z sqrt(2/(9n)))^3.
    const double k = 2.0 / (9.0 * na), q = na * std::pow(1.0 - k + opt_.arChiSquareZ * std::sqrt(k), 3);
    if (sol.bestSquaredNorm > q) return kNo;
  }
  if (sol.bootstrapSuccessRate < opt_.minSuccessRate && res_.ratio < opt_.ratioOverridingSuccessRate) return kNo;
  const Eigen::LLT<Eigen::MatrixXd> llt(Qa_);
  if (llt.info() != Eigen::Success) return kNo;
  const Eigen::VectorXd d = llt.solve(a_ - sol.best);
  const auto Ppa = Pxa_.topRows<3>();
  const Eigen::Vector3d shift = -(Ppa * d);
  if (opt_.arMaxShiftChi2 > 0) {
    const Eigen::LLT<Eigen::Matrix3d> prr(P.topLeftCorner<3, 3>());
    if (prr.info() != Eigen::Success || shift.dot(prr.solve(shift)) > opt_.arMaxShiftChi2) return kNo;
  }
  if (validator) {
    dxFixed_.noalias() = -(Pxa_ * d);
    if (!validator->acceptFix(dxFixed_, offender_)) return Outcome::ResidualRejected;
  }
  res_.position_m = x.head<3>() + shift;
  res_.covariance_m2 = P.topLeftCorner<3, 3>() - Ppa * llt.solve(Ppa.transpose());
  res_.integers = sol.best;
  res_.floatValues = a_;
  res_.fixed = true;
  res_.excludedSatellites = int(excluded_.size());
  return Outcome::Fixed;
}

const ArResult& AmbiguityResolver::resolve(const std::vector<ArCandidate>& cands,
                                           const Eigen::Ref<const Eigen::VectorXd>& x,
                                           const Eigen::Ref<const Eigen::MatrixXd>& P, FixValidator* validator) {
  res_.fixed = false;
  res_.ratio = 0;
  res_.attempts = 0;
  res_.excludedSatellites = res_.residualExclusions = 0;
  res_.ambiguities.clear();
  excluded_.clear();
  order_.clear();  // satellites by ascending elevation (each once), built at the first failure
  double firstRatio = -1;
  for (std::size_t nextByElevation = 0;;) {
    const Outcome o = attempt(cands, x, P, validator);
    if (o == Outcome::Fixed) return res_;
    if (firstRatio < 0) firstRatio = res_.ratio;
    if (!opt_.partialAr || int(excluded_.size()) >= opt_.maxPartialExclusions) break;
    bool candidate = false;
    for (const ArCandidate& c : cands) candidate |= c.sat == offender_;
    if (o == Outcome::ResidualRejected && candidate && !isExcluded(offender_)) {
      excluded_.push_back(offender_);
      ++res_.residualExclusions;
      continue;
    }
    if (order_.empty()) {
      for (const ArCandidate& c : cands) {
        bool seen = false;
        for (auto& s : order_) seen |= s.second == c.sat;
        if (!seen) order_.emplace_back(c.el_rad, c.sat);
      }
      std::sort(order_.begin(), order_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    }
    while (nextByElevation < order_.size() && isExcluded(order_[nextByElevation].second)) ++nextByElevation;
    if (nextByElevation >= order_.size()) break;
    excluded_.push_back(order_[nextByElevation++].second);
  }
  res_.ratio = std::max(res_.ratio, firstRatio);
  return res_;
}

}  // namespace gss::rtk
