#include <gss/graph/edges.h>

#include <gss/gnss/constants.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gss::graph {

namespace {
constexpr double kSagnacFactor = gnss::kOmegaEarthGps_radps / gnss::kSpeedOfLight_mps;  // [1/m]
}

double geometricRange_m(const Eigen::Vector3d& sat_m, const Eigen::Vector3d& rx_m) {
  return (sat_m - rx_m).norm() + kSagnacFactor * (sat_m.x() * rx_m.y() - sat_m.y() * rx_m.x());
}

Eigen::RowVector3d geometricRangeGradient(const Eigen::Vector3d& sat_m, const Eigen::Vector3d& rx_m) {
  const Eigen::Vector3d los = (sat_m - rx_m).normalized();
  return Eigen::RowVector3d(-los.x() - kSagnacFactor * sat_m.y(), -los.y() + kSagnacFactor * sat_m.x(), -los.z());
}

// ---- priors and relative edges ----------------------------------------------------------------

PositionPriorEdge::PositionPriorEdge(PositionVertex* x, const Eigen::Vector3d& prior_m, NoiseModel noise,
                                     RobustKernel kernel)
    : Edge({x}, 3, std::move(noise), kernel), prior_m_(prior_m) {}

void PositionPriorEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  r = static_cast<const PositionVertex*>(vertices()[0])->value() - prior_m_;
  if (J) (*J)[0].setIdentity();
}

AmbiguityPriorEdge::AmbiguityPriorEdge(AmbiguityVertex* n, double prior_cyc, double sigma_cyc)
    : Edge({n}, 1, NoiseModel::isotropic(1, sigma_cyc)), prior_cyc_(prior_cyc) {}

void AmbiguityPriorEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  r(0) = static_cast<const AmbiguityVertex*>(vertices()[0])->cycles() - prior_cyc_;
  if (J) (*J)[0](0, 0) = 1.0;
}

namespace {
std::vector<Vertex*> asVertices(const std::vector<AmbiguityVertex*>& ambiguities) {
  return std::vector<Vertex*>(ambiguities.begin(), ambiguities.end());
}
}  // namespace

AmbiguityCombinationEdge::AmbiguityCombinationEdge(const std::vector<AmbiguityVertex*>& ambiguities,
                                                   std::vector<double> coefficients, double value_cyc, double sigma_cyc)
    : Edge(asVertices(ambiguities), 1, NoiseModel::isotropic(1, sigma_cyc)),
      coefficients_(std::move(coefficients)),
      value_cyc_(value_cyc) {
  if (coefficients_.size() != ambiguities.size() || ambiguities.empty())
    throw std::invalid_argument("AmbiguityCombinationEdge: one coefficient per ambiguity");
}

void AmbiguityCombinationEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  double sum = 0;
  for (std::size_t i = 0; i < coefficients_.size(); ++i) {
    sum += coefficients_[i] * static_cast<const AmbiguityVertex*>(vertices()[i])->cycles();
    if (J) (*J)[i](0, 0) = coefficients_[i];
  }
  r(0) = sum - value_cyc_;
}

PositionDifferenceEdge::PositionDifferenceEdge(PositionVertex* xi, PositionVertex* xj,
                                               const Eigen::Vector3d& measured_m, NoiseModel noise)
    : Edge({xi, xj}, 3, std::move(noise)), measured_m_(measured_m) {}

void PositionDifferenceEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  const auto& xi = static_cast<const PositionVertex*>(vertices()[0])->value();
  const auto& xj = static_cast<const PositionVertex*>(vertices()[1])->value();
  r = xj - xi - measured_m_;
  if (J) {
    (*J)[0] = -Eigen::Matrix3d::Identity();
    (*J)[1].setIdentity();
  }
}

// ---- double differences -----------------------------------------------------------------------

DoubleDifferenceRange::DoubleDifferenceRange(const SatelliteGeometry& i, const SatelliteGeometry& j,
                                             const Eigen::Vector3d& base_m)
    : satI_m_(i.atRover_m),
      satJ_m_(j.atRover_m),
      base_m_(base_m),
      satIToBase_m_((i.atRover_m - base_m).norm()),
      satJToBase_m_((j.atRover_m - base_m).norm()),
      constant_m_((geometricRange_m(i.atRover_m, base_m) - geometricRange_m(i.atBase_m, base_m)) -
                  (geometricRange_m(j.atRover_m, base_m) - geometricRange_m(j.atBase_m, base_m))) {}

double DoubleDifferenceRange::rangeChange_m(const Eigen::Vector3d& sat_m, double satToBase_m,
                                            const Eigen::Vector3d& x_m, const Eigen::Vector3d& base_m) {
  const Eigen::Vector3d dx = x_m - base_m;
  const double satToX_m = (sat_m - x_m).norm();
  // |s-x|^2 - |s-b|^2 = -(x-b).(2s - x - b)
  const double geometric = -dx.dot(2.0 * sat_m - x_m - base_m) / (satToX_m + satToBase_m);
  return geometric + kSagnacFactor * (sat_m.x() * dx.y() - sat_m.y() * dx.x());
}

double DoubleDifferenceRange::value_m(const Eigen::Vector3d& x_m) const {
  return rangeChange_m(satI_m_, satIToBase_m_, x_m, base_m_) - rangeChange_m(satJ_m_, satJToBase_m_, x_m, base_m_) +
         constant_m_;
}

Eigen::RowVector3d DoubleDifferenceRange::gradient(const Eigen::Vector3d& x_m) const {
  return geometricRangeGradient(satI_m_, x_m) - geometricRangeGradient(satJ_m_, x_m);
}

DoubleDifferencePhaseEdge::DoubleDifferencePhaseEdge(PositionVertex* x, AmbiguityVertex* ni, AmbiguityVertex* nj,
                                                     const DoubleDifferenceRange& range, double wavelength_m,
                                                     double ddPhase_m, double corrections_m, double sigma_m,
                                                     RobustKernel kernel)
    : Edge({x, ni, nj}, 1, NoiseModel::isotropic(1, sigma_m), kernel),
      range_(range),
      wavelength_m_(wavelength_m),
      ddPhase_m_(ddPhase_m),
      corrections_m_(corrections_m) {}

void DoubleDifferencePhaseEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  const auto& x = static_cast<const PositionVertex*>(vertices()[0])->value();
  const double ni = static_cast<const AmbiguityVertex*>(vertices()[1])->cycles();
  const double nj = static_cast<const AmbiguityVertex*>(vertices()[2])->cycles();
  r(0) = wavelength_m_ * (ni - nj) + range_.value_m(x) + corrections_m_ - ddPhase_m_;
  if (J) {
    (*J)[0] = range_.gradient(x);
    (*J)[1](0, 0) = wavelength_m_;
    (*J)[2](0, 0) = -wavelength_m_;
  }
}

DoubleDifferenceCodeEdge::DoubleDifferenceCodeEdge(PositionVertex* x, const DoubleDifferenceRange& range,
                                                   double ddCode_m, double corrections_m, double sigma_m,
                                                   RobustKernel kernel)
    : Edge({x}, 1, NoiseModel::isotropic(1, sigma_m), kernel),
      range_(range),
      ddCode_m_(ddCode_m),
      corrections_m_(corrections_m) {}

void DoubleDifferenceCodeEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  const auto& x = static_cast<const PositionVertex*>(vertices()[0])->value();
  r(0) = range_.value_m(x) + corrections_m_ - ddCode_m_;
  if (J) (*J)[0] = range_.gradient(x);
}

Eigen::MatrixXd doubleDifferenceCovariance(const Eigen::VectorXd& sdSigma_m) {
  const int m = static_cast<int>(sdSigma_m.size()) - 1;
  if (m < 1) throw std::invalid_argument("doubleDifferenceCovariance: need a reference and >= 1 other");
  const double refVariance = sdSigma_m(0) * sdSigma_m(0);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(m, m, refVariance);
  cov.diagonal() += sdSigma_m.tail(m).array().square().matrix();
  return cov;
}

namespace {
std::vector<Vertex*> groupVertices(PositionVertex* x, AmbiguityVertex* nRef, const std::vector<AmbiguityVertex*>& others) {
  std::vector<Vertex*> v{x, nRef};
  v.insert(v.end(), others.begin(), others.end());
  return v;
}
}  // namespace

DoubleDifferenceGroupEdge::DoubleDifferenceGroupEdge(PositionVertex* x, AmbiguityVertex* nRef,
                                                     const std::vector<AmbiguityVertex*>& nOthers,
                                                     std::vector<DoubleDifferenceRange> ranges, double wavelength_m,
                                                     Eigen::VectorXd dd_m, Eigen::VectorXd corrections_m,
                                                     const Eigen::MatrixXd& covariance_m2, RobustKernel kernel)
    : Edge(groupVertices(x, nRef, nOthers), static_cast<int>(nOthers.size()), NoiseModel::fromCovariance(covariance_m2),
           kernel),
      wavelength_m_(wavelength_m) {
  if (ranges.size() != nOthers.size())
    throw std::invalid_argument("DoubleDifferenceGroupEdge: sizes of ranges/DDs/corrections differ");
  setMembers(ranges, dd_m, corrections_m, nullptr);
}

DoubleDifferenceGroupEdge::DoubleDifferenceGroupEdge(PositionVertex* x, std::vector<DoubleDifferenceRange> ranges,
                                                     Eigen::VectorXd dd_m, Eigen::VectorXd corrections_m,
                                                     const Eigen::MatrixXd& covariance_m2, RobustKernel kernel)
    : Edge({x}, static_cast<int>(ranges.size()), NoiseModel::fromCovariance(covariance_m2), kernel),
      wavelength_m_(0.0) {
  if (ranges.empty()) throw std::invalid_argument("DoubleDifferenceGroupEdge: sizes of ranges/DDs/corrections differ");
  setMembers(ranges, dd_m, corrections_m, nullptr);
}

DoubleDifferenceGroupEdge::DoubleDifferenceGroupEdge(PositionVertex* x, AmbiguityVertex* nRef,
                                                     const std::vector<AmbiguityVertex*>& nOthers,
                                                     const std::vector<DoubleDifferenceRange>& ranges, double wavelength_m,
                                                     const Eigen::VectorXd& dd_m, const Eigen::VectorXd& corrections_m,
                                                     NoiseModel noise, RobustKernel kernel)
    : DoubleDifferenceGroupEdge(x, nRef, nOthers, ranges, wavelength_m, std::vector<double>{}, dd_m, corrections_m,
                                std::move(noise), kernel) {}

DoubleDifferenceGroupEdge::DoubleDifferenceGroupEdge(PositionVertex* x, AmbiguityVertex* nRef,
                                                     const std::vector<AmbiguityVertex*>& nOthers,
                                                     const std::vector<DoubleDifferenceRange>& ranges, double refWavelength_m,
                                                     const std::vector<double>& otherWavelengths_m, const Eigen::VectorXd& dd_m,
                                                     const Eigen::VectorXd& corrections_m, NoiseModel noise, RobustKernel kernel)
    : Edge(groupVertices(x, nRef, nOthers), static_cast<int>(nOthers.size()), std::move(noise), kernel),
      wavelength_m_(refWavelength_m) {
  if (ranges.size() != nOthers.size() || (!otherWavelengths_m.empty() && otherWavelengths_m.size() != nOthers.size()))
    throw std::invalid_argument("DoubleDifferenceGroupEdge: sizes of ranges/DDs/corrections/wavelengths differ");
  setMembers(ranges, dd_m, corrections_m, nullptr);
  setWavelengths(refWavelength_m, otherWavelengths_m);
}

DoubleDifferenceGroupEdge::DoubleDifferenceGroupEdge(PositionVertex* x, const std::vector<DoubleDifferenceRange>& ranges,
                                                     const Eigen::VectorXd& dd_m, const Eigen::VectorXd& corrections_m,
                                                     NoiseModel noise, RobustKernel kernel)
    : Edge({x}, static_cast<int>(ranges.size()), std::move(noise), kernel), wavelength_m_(0.0) {
  if (ranges.empty()) throw std::invalid_argument("DoubleDifferenceGroupEdge: sizes of ranges/DDs/corrections differ");
  setMembers(ranges, dd_m, corrections_m, nullptr);
}

DoubleDifferenceGroupEdge::DoubleDifferenceGroupEdge(PositionVertex* x, AmbiguityVertex* nRef,
                                                     const std::vector<AmbiguityVertex*>& nOthers,
                                                     const std::vector<DoubleDifferenceRange>& ranges, SharedPositions shared,
                                                     double refWavelength_m, const std::vector<double>& otherWavelengths_m,
                                                     const Eigen::VectorXd& dd_m, const Eigen::VectorXd& corrections_m,
                                                     NoiseModel noise, RobustKernel kernel)
    : Edge(nRef ? groupVertices(x, nRef, nOthers) : std::vector<Vertex*>{x}, static_cast<int>(ranges.size()),
           std::move(noise), kernel),
      wavelength_m_(nRef ? refWavelength_m : 0.0) {
  if (ranges.empty() || (nRef && ranges.size() != nOthers.size()) || shared.sats_m.size() != ranges.size() + 1 ||
      (nRef && !otherWavelengths_m.empty() && otherWavelengths_m.size() != nOthers.size()))
    throw std::invalid_argument("DoubleDifferenceGroupEdge: sizes of ranges/DDs/corrections/wavelengths/positions differ");
  setMembers(ranges, dd_m, corrections_m, &shared);
  if (nRef) setWavelengths(refWavelength_m, otherWavelengths_m);
}

void DoubleDifferenceGroupEdge::setWavelengths(double refWavelength_m, const std::vector<double>& otherWavelengths_m) {
  if (std::any_of(otherWavelengths_m.begin(), otherWavelengths_m.end(), [&](double l) { return l != refWavelength_m; })) {
    otherWavelengths_m_ = std::make_unique<double[]>(otherWavelengths_m.size());
    std::copy(otherWavelengths_m.begin(), otherWavelengths_m.end(), otherWavelengths_m_.get());
  }
}

void DoubleDifferenceGroupEdge::setMembers(const std::vector<DoubleDifferenceRange>& ranges, const Eigen::VectorXd& dd_m,
                                           const Eigen::VectorXd& corrections_m, const SharedPositions* shared) {
  const size_t m = ranges.size();
  if (static_cast<size_t>(dd_m.size()) != m || static_cast<size_t>(corrections_m.size()) != m)
    throw std::invalid_argument("DoubleDifferenceGroupEdge: sizes of ranges/DDs/corrections differ");
  const DoubleDifferenceRange& first = ranges.front();
  if (shared) {
    refSat_m_ = shared->sats_m.front();
    base_m_ = &shared->base_m;
  } else {
    owned_ = std::make_unique<Eigen::Vector3d[]>(m + 2);
    owned_[0] = first.satI_m_;
    owned_[m + 1] = first.base_m_;
    refSat_m_ = &owned_[0];
    base_m_ = &owned_[m + 1];
  }
  refSatToBase_m_ = first.satIToBase_m_;
  members_ = std::make_unique<Member[]>(m);
  for (size_t k = 0; k < m; ++k) {
    const DoubleDifferenceRange& r = ranges[k];
    if (r.satI_m_ != *refSat_m_ || r.base_m_ != *base_m_)
      throw std::invalid_argument("DoubleDifferenceGroupEdge: the ranges do not share the reference and the base");
    const Eigen::Vector3d* sat = shared ? shared->sats_m[k + 1] : &(owned_[k + 1] = r.satJ_m_);
    if (*sat != r.satJ_m_) throw std::invalid_argument("DoubleDifferenceGroupEdge: shared position differs from the range's");
    const Eigen::Index i = static_cast<Eigen::Index>(k);
    members_[k] = {sat, r.satJToBase_m_, r.constant_m_ + corrections_m(i) - dd_m(i)};
  }
}

void DoubleDifferenceGroupEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  const auto& x = static_cast<const PositionVertex*>(vertices()[0])->value();
  const int m = residualDimension();
  // DDrho_k = [rho(s_ref, x) - rho(s_ref, b)] - [rho(s_k, x) - rho(s_k, b)] + constant_k
  const Eigen::Vector3d& base = *base_m_;
  const double refChange = DoubleDifferenceRange::rangeChange_m(*refSat_m_, refSatToBase_m_, x, base);
  for (int k = 0; k < m; ++k) {
    const Member& d = members_[static_cast<size_t>(k)];
    r(k) = refChange - DoubleDifferenceRange::rangeChange_m(*d.sat_m, d.satToBase_m, x, base) + d.offset_m;
  }
  if (hasAmbiguities()) {
    const double nRef = static_cast<const AmbiguityVertex*>(vertices()[1])->cycles();
    auto n = [&](int k) { return static_cast<const AmbiguityVertex*>(vertices()[2 + k])->cycles(); };
    if (!otherWavelengths_m_) {
      for (int k = 0; k < m; ++k) r(k) += wavelength_m_ * (nRef - n(k));
    } else {
      // lambda_ref N_ref - lambda_k N_k as lambda_k (N_ref - N_k) + (lambda_ref - lambda_k) N_ref:
      // the products of ~1e7-cycle SD values do not cancel in the small DD.
      for (int k = 0; k < m; ++k) {
        const double lk = otherWavelengths_m_[std::size_t(k)];
        r(k) += lk * (nRef - n(k)) + (wavelength_m_ - lk) * nRef;
      }
    }
  }
  if (!J) return;
  const Eigen::RowVector3d refGradient = geometricRangeGradient(*refSat_m_, x);
  for (int k = 0; k < m; ++k) (*J)[0].row(k) = refGradient - geometricRangeGradient(*members_[static_cast<size_t>(k)].sat_m, x);
  if (!hasAmbiguities()) return;
  for (int k = 0; k < m; ++k) {
    (*J)[2 + k].setZero();
    (*J)[2 + k](k, 0) = -otherWavelength_m(k);
  }
  (*J)[1].setConstant(wavelength_m_);  // d r_k / d N_ref = lambda_ref for every k
}

// ---- inter-system differences ------------------------------------------------------------------

namespace {
std::vector<Vertex*> interSystemVertices(PositionVertex* x, const std::vector<InterSystemBiasVertex*>& biases,
                                         const std::vector<AmbiguityVertex*>& ambiguities) {
  std::vector<Vertex*> v{x};
  v.insert(v.end(), biases.begin(), biases.end());
  v.insert(v.end(), ambiguities.begin(), ambiguities.end());
  return v;
}

/** W_S = sum 1/sigma_i^2 per system index. */
std::vector<double> systemWeights(const std::vector<InterSystemDifferenceEdge::Member>& members, int numSystems) {
  std::vector<double> w(std::size_t(std::max(numSystems, 0)), 0.0);
  for (const InterSystemDifferenceEdge::Member& m : members) {
    if (m.system < 0 || m.system >= numSystems || !(m.sigma_m > 0))
      throw std::invalid_argument("InterSystemDifferenceEdge: a member's system index or sigma is invalid");
    w[std::size_t(m.system)] += 1.0 / (m.sigma_m * m.sigma_m);
  }
  for (double x : w)
    if (!(x > 0)) throw std::invalid_argument("InterSystemDifferenceEdge: every system needs a member");
  return w;
}
}  // namespace

NoiseModel InterSystemDifferenceEdge::noiseOf(const std::vector<Member>& members, int numSystems) {
  const std::vector<double> w = systemWeights(members, numSystems);
  Eigen::VectorXd sigmas(numSystems);
  for (int j = 0; j < numSystems; ++j) sigmas(j) = 1.0 / std::sqrt(w[std::size_t(j)]);  // sigma of mu_j
  return NoiseModel::doubleDifference(sigmas);
}

InterSystemDifferenceEdge::InterSystemDifferenceEdge(PositionVertex* x, const std::vector<InterSystemBiasVertex*>& biases,
                                                     const std::vector<AmbiguityVertex*>& ambiguities,
                                                     const std::vector<Member>& members, const Eigen::Vector3d* base_m,
                                                     RobustKernel kernel)
    : Edge(interSystemVertices(x, biases, ambiguities), int(biases.size()), noiseOf(members, int(biases.size()) + 1),
           kernel),
      terms_(std::make_unique<Term[]>(members.size())),
      sd_m_(std::make_unique<double[]>(members.size())),
      numTerms_(members.size()),
      offset_m_(std::make_unique<double[]>(biases.size())),
      base_m_(base_m) {
  if (biases.empty() || !base_m || (!ambiguities.empty() && ambiguities.size() != members.size()))
    throw std::invalid_argument("InterSystemDifferenceEdge: needs >= 2 systems, a base and one ambiguity per member");
  const int rows = int(biases.size());
  const std::vector<double> w = systemWeights(members, rows + 1);
  std::fill(offset_m_.get(), offset_m_.get() + rows, 0.0);
  for (std::size_t i = 0; i < members.size(); ++i) {
    const Member& m = members[i];
    if (i > 0 && m.system < members[i - 1].system)
      throw std::invalid_argument("InterSystemDifferenceEdge: members must be sorted by system");
    const double wi = 1.0 / (m.sigma_m * m.sigma_m);
    Term& t = terms_[i];
    t.sat_m = m.sat_m;
    t.satToBase_m = m.satToBase_m;
    t.wavelength_m = m.wavelength_m;
    t.row = m.system - 1;
    t.coefficient = m.system == 0 ? wi / w[0] : -wi / w[std::size_t(m.system)];
    sd_m_[i] = m.sd_m;
    if (t.row < 0)
      for (int j = 0; j < rows; ++j) offset_m_[std::size_t(j)] -= t.coefficient * m.sd_m;
    else
      offset_m_[std::size_t(t.row)] -= t.coefficient * m.sd_m;
  }
}

void InterSystemDifferenceEdge::memberResiduals(std::vector<double>& out) const {
  const auto& x = static_cast<const PositionVertex*>(vertices()[0])->value();
  const int rows = residualDimension();
  const bool phase = hasAmbiguities();
  const std::size_t firstAmbiguity = std::size_t(1 + rows);
  // The SD measurement of member i: sd_i = -offset share; recover it from the coefficient form.
  out.resize(numTerms_);
  for (std::size_t i = 0; i < numTerms_; ++i) {
    const Term& t = terms_[i];
    double y = DoubleDifferenceRange::rangeChange_m(*t.sat_m, t.satToBase_m, x, *base_m_) - sd_m_[i];
    if (phase) y += t.wavelength_m * static_cast<const AmbiguityVertex*>(vertices()[firstAmbiguity + i])->cycles();
    if (t.row >= 0) y -= static_cast<const InterSystemBiasVertex*>(vertices()[std::size_t(1 + t.row)])->meters();
    out[i] = y;
  }
}

void InterSystemDifferenceEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  const auto& x = static_cast<const PositionVertex*>(vertices()[0])->value();
  const int rows = residualDimension();
  const bool phase = hasAmbiguities();
  for (int j = 0; j < rows; ++j)
    r(j) = offset_m_[std::size_t(j)] + static_cast<const InterSystemBiasVertex*>(vertices()[std::size_t(1 + j)])->meters();
  // sum c_i lambda_i N_i as sum c_i lambda_i (N_i - N_0) + N_0 sum c_i lambda_i: SD values of ~1e7
  // cycles, whose products would not cancel to the precision of the small residual.
  const std::size_t firstAmbiguity = std::size_t(1 + rows);
  auto n = [&](std::size_t i) { return static_cast<const AmbiguityVertex*>(vertices()[firstAmbiguity + i])->cycles(); };
  const double n0 = phase ? n(0) : 0.0;
  for (std::size_t i = 0; i < numTerms_; ++i) {
    const Term& t = terms_[i];
    double y = DoubleDifferenceRange::rangeChange_m(*t.sat_m, t.satToBase_m, x, *base_m_);
    if (phase) y += t.wavelength_m * (n(i) - n0);
    const double term = t.coefficient * y + (phase ? t.coefficient * t.wavelength_m * n0 : 0.0);
    if (t.row < 0)
      r.array() += term;
    else
      r(t.row) += term;
  }
  if (!J) return;
  (*J)[0].setZero();
  for (int j = 0; j < rows; ++j) {
    (*J)[std::size_t(1 + j)].setZero();
    (*J)[std::size_t(1 + j)](j, 0) = 1.0;
  }
  for (std::size_t i = 0; i < numTerms_; ++i) {
    const Term& t = terms_[i];
    const Eigen::RowVector3d g = t.coefficient * geometricRangeGradient(*t.sat_m, x);
    if (t.row < 0)
      (*J)[0].rowwise() += g;
    else
      (*J)[0].row(t.row) += g;
    if (!phase) continue;
    Eigen::MatrixXd& jn = (*J)[firstAmbiguity + i];
    if (t.row < 0)
      jn.setConstant(t.coefficient * t.wavelength_m);
    else {
      jn.setZero();
      jn(t.row, 0) = t.coefficient * t.wavelength_m;
    }
  }
}

DopplerDisplacementGroupEdge::DopplerDisplacementGroupEdge(PositionVertex* x0, PositionVertex* x1, double dt_s,
                                                           Eigen::MatrixXd losDifferences,
                                                           Eigen::VectorXd rangeRateDifferences_mps,
                                                           const Eigen::MatrixXd& covariance_m2ps2, RobustKernel kernel)
    : Edge({x0, x1}, static_cast<int>(losDifferences.rows()), NoiseModel::fromCovariance(covariance_m2ps2), kernel),
      dt_s_(dt_s),
      u_(std::move(losDifferences)),
      z_mps_(std::move(rangeRateDifferences_mps)) {
  if (!(dt_s_ > 0.0) || u_.cols() != 3 || u_.rows() != z_mps_.size() || u_.rows() == 0)
    throw std::invalid_argument("DopplerDisplacementGroupEdge: bad sizes or dt");
}

DopplerDisplacementGroupEdge::DopplerDisplacementGroupEdge(PositionVertex* x0, PositionVertex* x1, double dt_s,
                                                           Eigen::MatrixXd losDifferences,
                                                           Eigen::VectorXd rangeRateDifferences_mps, NoiseModel noise,
                                                           RobustKernel kernel)
    : Edge({x0, x1}, static_cast<int>(losDifferences.rows()), std::move(noise), kernel),
      dt_s_(dt_s),
      u_(std::move(losDifferences)),
      z_mps_(std::move(rangeRateDifferences_mps)) {
  if (!(dt_s_ > 0.0) || u_.cols() != 3 || u_.rows() != z_mps_.size() || u_.rows() == 0)
    throw std::invalid_argument("DopplerDisplacementGroupEdge: bad sizes or dt");
}

void DopplerDisplacementGroupEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  const auto& x0 = static_cast<const PositionVertex*>(vertices()[0])->value();
  const auto& x1 = static_cast<const PositionVertex*>(vertices()[1])->value();
  r = u_ * ((x1 - x0) / dt_s_) - z_mps_;
  if (!J) return;
  (*J)[0] = -u_ / dt_s_;
  (*J)[1] = u_ / dt_s_;
}

// ---- motion -------------------------------------------------------------------------------------

namespace {
NoiseModel jerkNoise(const Eigen::Vector4d& t, double horizontalSqrtPsd, double verticalSqrtPsd) {
  const double dtMean = (t(3) - t(0)) / 3.0;
  if (!(dtMean > 0.0)) throw std::invalid_argument("WhiteJerkEdge: times must increase");
  const double factor = std::sqrt(11.0 / 20.0 / dtMean);  // sigma_j = sqrt(q * 11/20 / dt)
  return NoiseModel::diagonal(Eigen::Vector3d(horizontalSqrtPsd, horizontalSqrtPsd, verticalSqrtPsd) * factor);
}
}  // namespace

WhiteJerkEdge::WhiteJerkEdge(PositionVertex* x0, PositionVertex* x1, PositionVertex* x2, PositionVertex* x3,
                             const Eigen::Vector4d& times_s, const Eigen::Matrix3d& ecefToEnu,
                             double horizontalSqrtPsd, double verticalSqrtPsd)
    : Edge({x0, x1, x2, x3}, 3, jerkNoise(times_s, horizontalSqrtPsd, verticalSqrtPsd)), ecefToEnu_(ecefToEnu) {
  for (int i = 0; i < 4; ++i) {
    double denominator = 1.0;
    for (int k = 0; k < 4; ++k)
      if (k != i) denominator *= times_s(i) - times_s(k);
    if (denominator == 0.0) throw std::invalid_argument("WhiteJerkEdge: repeated time");
    coefficients_(i) = 6.0 / denominator;
  }
}

void WhiteJerkEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) jerk += coefficients_(i) * static_cast<const PositionVertex*>(vertices()[i])->value();
  r = ecefToEnu_ * jerk;
  if (J)
    for (int i = 0; i < 4; ++i) (*J)[i] = coefficients_(i) * ecefToEnu_;
}

NoReverseEdge::NoReverseEdge(PositionVertex* x0, PositionVertex* x1, const Eigen::Vector3d& direction, double sigma_m)
    : Edge({x0, x1}, 1, NoiseModel::isotropic(1, sigma_m)), direction_(direction) {}

void NoReverseEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  const double along_m = direction_.dot(static_cast<const PositionVertex*>(vertices()[1])->value() -
                                        static_cast<const PositionVertex*>(vertices()[0])->value());
  r(0) = std::min(0.0, along_m);
  if (!J) return;
  const double active = along_m < 0.0 ? 1.0 : 0.0;
  (*J)[0] = -active * direction_.transpose();
  (*J)[1] = active * direction_.transpose();
}

namespace {
NoiseModel whiteAccelerationNoise(double dt, double q) {
  if (!(dt > 0.0) || !(q > 0.0)) throw std::invalid_argument("ConstantVelocityEdge: dt and q must be > 0");
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(6, 6);
  const Eigen::Matrix3d i3 = Eigen::Matrix3d::Identity();
  cov.topLeftCorner<3, 3>() = q * dt * dt * dt / 3.0 * i3;
  cov.topRightCorner<3, 3>() = q * dt * dt / 2.0 * i3;
  cov.bottomLeftCorner<3, 3>() = q * dt * dt / 2.0 * i3;
  cov.bottomRightCorner<3, 3>() = q * dt * i3;
  return NoiseModel::fromCovariance(cov);
}
}  // namespace

ConstantVelocityEdge::ConstantVelocityEdge(PositionVertex* x0, VelocityVertex* v0, PositionVertex* x1,
                                           VelocityVertex* v1, double dt_s, double accelerationPsd_m2ps3)
    : Edge({x0, v0, x1, v1}, 6, whiteAccelerationNoise(dt_s, accelerationPsd_m2ps3)), dt_s_(dt_s) {}

void ConstantVelocityEdge::evaluateError(Eigen::Ref<Eigen::VectorXd> r, Jacobians* J) const {
  const auto& x0 = static_cast<const PositionVertex*>(vertices()[0])->value();
  const auto& v0 = static_cast<const VelocityVertex*>(vertices()[1])->value();
  const auto& x1 = static_cast<const PositionVertex*>(vertices()[2])->value();
  const auto& v1 = static_cast<const VelocityVertex*>(vertices()[3])->value();
  r.head<3>() = x1 - x0 - dt_s_ * v0;
  r.tail<3>() = v1 - v0;
  if (!J) return;
  const Eigen::Matrix3d i3 = Eigen::Matrix3d::Identity();
  for (auto& j : *J) j.setZero();
  (*J)[0].topRows<3>() = -i3;
  (*J)[1].topRows<3>() = -dt_s_ * i3;
  (*J)[1].bottomRows<3>() = -i3;
  (*J)[2].topRows<3>() = i3;
  (*J)[3].bottomRows<3>() = i3;
}

}  // namespace gss::graph
