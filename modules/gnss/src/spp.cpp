#include "gss/gnss/spp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "gss/gnss/constants.h"
#include "gss/gnss/signal.h"

namespace gss::gnss {

namespace {

constexpr int kMaxUnknowns = 3 + kNumSystems;
using NormalMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxUnknowns>;
using NormalVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;
constexpr double kMaxEphemerisVariance_m2 = 300.0 * 300.0;  // beyond: ephemeris unusable
constexpr double kNoTropoModelStd_m = 3.0;

// Nominal URA values [m] of URA index 0..14 (IS-GPS-200 20.3.3.3.1.3).
constexpr double kUraNominal_m[] = {2.4, 3.4, 4.85, 6.85, 9.65, 13.65, 24.0, 48.0, 96.0,
                                    192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};

const char* const kCodePriority[kNumSystems] = {
    "CPYWMNSL",  // GPS
    "PC",        // GLONASS (P before C/A, as RTKLIB)
    "CABXZ",     // Galileo
    "IQX",       // BeiDou (band 2 = B1I)
    "CSLXZ",     // QZSS
    "C",         // SBAS (not positioned)
    "",          // IRNSS (no L1 in RINEX numbering used here)
};
char primaryBand(GnssSystem sys) { return sys == GnssSystem::BeiDou ? '2' : '1'; }

}  // namespace

const char* toString(SppStatus s) {
  switch (s) {
    case SppStatus::Ok: return "ok";
    case SppStatus::TooFewSatellites: return "too few satellites";
    case SppStatus::SingularGeometry: return "singular geometry";
    case SppStatus::NotConverged: return "not converged";
    case SppStatus::FailedResidualTest: return "failed residual test";
    case SppStatus::NoRedundancy: return "no redundant satellite";
  }
  return "?";
}

const SignalObservation* selectSppSignal(const ObservationEpoch& epoch, const SatelliteObservation& sat) {
  const char band = primaryBand(sat.sat.sys);
  for (const char* a = kCodePriority[int(sat.sat.sys)]; *a; ++a) {
    const SignalObservation* s = epoch.find(sat, SignalCode{band, *a});
    if (s && hasValue(s->pseudorange_m) && s->pseudorange_m > 0.0) return s;
  }
  return nullptr;
}

double ephemerisVariance_m2(GnssSystem sys, double accuracy_m, double glonassStd_m) {
  switch (sys) {
    case GnssSystem::GLONASS: return glonassStd_m * glonassStd_m;
    case GnssSystem::Galileo: {
      // SISA is broadcast on a fine grid; > 500 m or unset means "no accuracy prediction".
      const double s = accuracy_m > 0.0 && accuracy_m <= 500.0 ? accuracy_m : 500.0;
      return s * s;
    }
    default:
      for (double ura : kUraNominal_m)
        if (accuracy_m <= ura) return ura * ura;
      return accuracy_m * accuracy_m;
  }
}

SppSolver::SppSolver(SppOptions options) : opt_(options), chiSquareLimits_(1.0 - options.chiSquareFalseAlarm) {}

int SppSolver::clockGroup(GnssSystem sys) const {
  return sys == GnssSystem::QZSS && opt_.qzssSharesGpsClock ? int(GnssSystem::GPS) : int(sys);
}

const SppSolution& SppSolver::solve(const ObservationEpoch& epoch, const EphemerisStore& eph,
                                    const Eigen::Vector3d& initial_m) {
  iono_ = BroadcastIonosphere(eph.iono(), opt_.useBeidouKlobuchar);  // 16 coefficients: cheap to refresh
  meas_.clear();
  for (const SatelliteObservation& so : epoch.satellites) {
    const GnssSystem sys = so.sat.sys;
    if (!isPositioningSystem(sys) || !(opt_.systems & systemBit(sys)) || opt_.excludedSatellites.contains(so.sat))
      continue;
    const SignalObservation* sig = selectSppSignal(epoch, so);
    if (!sig) continue;
    SignalGeometry g;
    if (!computeSignalGeometry(eph, so.sat, epoch.time, sig->pseudorange_m, g) || !g.sat.healthy) continue;
    SppMeasurement m;
    m.sat = so.sat;
    m.band = sig->code.band;
    m.pseudorange_m = sig->pseudorange_m;
    int channel = so.glonassChannel;
    if (sys == GnssSystem::GLONASS && !so.glonassChannelKnown) channel = eph.glonassChannel(so.sat).value_or(0);
    m.freq_Hz = carrierFrequency_Hz(sys, m.band, channel);
    m.satPos_m = g.sat.pos_m;
    m.satClock_s = g.sat.clockBias_s + eph.groupDelay_s(so.sat, m.band, g.txTime);
    m.ephemerisVariance_m2 = ephemerisVariance_m2(sys, g.sat.accuracy_m, opt_.glonassEphemerisStd_m);
    if (m.ephemerisVariance_m2 > kMaxEphemerisVariance_m2) continue;
    meas_.push_back(m);
  }
  return solve(epoch.time, meas_, iono_, initial_m);
}

const SppSolution& SppSolver::solve(const GpsTime& time, const std::vector<SppMeasurement>& meas,
                                    const BroadcastIonosphere& iono, const Eigen::Vector3d& initial_m) {
  excluded_.assign(meas.size(), 0);
  excludedSats_.clear();
  sol_.excludedSatellites.clear();
  estimate(time, meas, iono, initial_m, sol_);
  if (sol_.status == SppStatus::FailedResidualTest && opt_.maxExclusions > 0) runFaultExclusion(time, meas, iono, initial_m);
  return sol_;
}

int SppSolver::buildRows(const GpsTime& time, const std::vector<SppMeasurement>& meas, const BroadcastIonosphere& iono,
                         const Eigen::Vector3d& rx, const std::array<double, kNumSystems>& clk, SppSolution& out) {
  rows_.clear();
  const Geodetic geo = ecefToGeodetic(rx);
  // At (or near) the Earth's centre there is no horizon: every satellite counts as at zenith and
  // the atmosphere models return 0 (they need a height near the surface).
  const bool atCentre = geo.height_m <= -kWgs84A_m + 1.0 || rx.norm() < 1.0;
  for (std::size_t i = 0; i < meas.size(); ++i) {
    const SppMeasurement& m = meas[i];
    SppSatelliteResult& r = out.satellites[i];
    r.sat = m.sat;
    r.used = false;
    r.excluded = excluded_[i] != 0;
    const double range = geometricRangeSagnac_m(m.satPos_m, rx);
    if (!(range > 0.0)) continue;
    const Eigen::Vector3d los = (m.satPos_m - rx) / (m.satPos_m - rx).norm();
    AzEl ae{0.0, kPi / 2.0};
    if (!atCentre) ae = azimuthElevation(geo, rx, m.satPos_m);
    r.az_rad = ae.az_rad;
    r.el_rad = ae.el_rad;
    if (r.excluded || ae.el_rad < opt_.elevationMask_rad) continue;

    BroadcastIonosphere::Delay ion;
    if (opt_.useIonosphere) ion = iono.delay(m.sat.sys, m.freq_Hz, geo, ae, time);
    else ion.variance_m2 = 25.0;
    double trop = 0.0, tropVar = kNoTropoModelStd_m * kNoTropoModelStd_m;
    if (opt_.useTroposphere) {
      trop = saastamoinenSlantDelay_m(geo, ae.el_rad);
      tropVar = saastamoinenVariance_m2(ae.el_rad);
    }
    const int g = clockGroup(m.sat.sys);
    const double sinEl = std::sin(ae.el_rad);
    const double fact = m.sat.sys == GnssSystem::GLONASS ? opt_.glonassErrorFactor : 1.0;
    const double elTerm = opt_.elevationWeightPower == 2 ? sinEl * sinEl : sinEl;
    const double var = fact * fact * (opt_.errorA_m * opt_.errorA_m + opt_.errorB_m * opt_.errorB_m / elTerm) +
                       m.ephemerisVariance_m2 + opt_.codeBiasStd_m * opt_.codeBiasStd_m + ion.variance_m2 + tropVar;
    Row row;
    row.meas = int(i);
    row.group = g;
    row.los = los;
    row.residual_m = m.pseudorange_m - (range + clk[g] - kSpeedOfLight_mps * m.satClock_s + ion.delay_m + trop);
    row.sigma_m = std::sqrt(var);
    r.used = true;
    r.residual_m = row.residual_m;
    r.sigma_m = row.sigma_m;
    rows_.push_back(row);
  }
  return int(rows_.size());
}

void SppSolver::estimate(const GpsTime& time, const std::vector<SppMeasurement>& meas, const BroadcastIonosphere& iono,
                         const Eigen::Vector3d& initial_m, SppSolution& out) {
  out.time = time;
  out.satellites.resize(meas.size());
  out.hasClock.fill(false);
  out.clockBias_m.fill(0.0);
  out.numSatellites = 0;
  out.chiSquare = 0.0;
  out.degreesOfFreedom = 0;
  out.dops = Dops{};
  out.status = SppStatus::NotConverged;
  Eigen::Vector3d x = initial_m.allFinite() ? initial_m : Eigen::Vector3d::Zero();
  std::array<double, kNumSystems> clk{};
  for (int iter = 0; iter < opt_.maxIterations; ++iter) {
    out.iterations = iter + 1;
    const int n = buildRows(time, meas, iono, x, clk, out);
    // Columns 3.. : one clock per group that has satellites.
    std::array<int, kNumSystems> column;
    column.fill(-1);
    int nx = 3;
    for (const Row& r : rows_)
      if (column[r.group] < 0) column[r.group] = nx++;
    out.numSatellites = n;
    if (n < nx) {
      out.status = SppStatus::TooFewSatellites;
      return;
    }
    NormalMatrix N = NormalMatrix::Zero(nx, nx);
    NormalVector b = NormalVector::Zero(nx);
    double chi2 = 0.0;
    for (const Row& r : rows_) {
      NormalVector a = NormalVector::Zero(nx);
      a.head<3>() = -r.los / r.sigma_m;
      a(column[r.group]) = 1.0 / r.sigma_m;
      const double w = r.residual_m / r.sigma_m;
      N.noalias() += a * a.transpose();
      b += a * w;
      chi2 += w * w;
    }
    Eigen::LLT<NormalMatrix> llt(N);
    // Pivots of the Cholesky factor: a ratio below 1e-12 means a (numerically) rank-deficient geometry.
    const auto pivots = llt.matrixLLT().diagonal().array().square();
    if (llt.info() != Eigen::Success || !(pivots.minCoeff() > 1e-12 * pivots.maxCoeff())) {
      out.status = SppStatus::SingularGeometry;
      return;
    }
    const NormalVector dx = llt.solve(b);
    x += dx.head<3>();
    for (int g = 0; g < kNumSystems; ++g)
      if (column[g] >= 0) clk[std::size_t(g)] += dx(column[g]);
    if (!dx.allFinite()) {
      out.status = SppStatus::SingularGeometry;
      return;
    }
    if (dx.norm() < opt_.convergence_m) {
      const NormalMatrix Q = llt.solve(NormalMatrix::Identity(nx, nx));
      out.position_m = x;
      out.covariance_m2 = Q.topLeftCorner<3, 3>();
      for (int g = 0; g < kNumSystems; ++g) {
        out.hasClock[std::size_t(g)] = column[g] >= 0;
        out.clockBias_m[std::size_t(g)] = clk[std::size_t(g)];
      }
      if (opt_.qzssSharesGpsClock && out.hasClock[int(GnssSystem::GPS)]) {
        bool anyQzss = false;
        for (const Row& r : rows_) anyQzss |= meas[std::size_t(r.meas)].sat.sys == GnssSystem::QZSS;
        out.hasClock[int(GnssSystem::QZSS)] = anyQzss;
        out.clockBias_m[int(GnssSystem::QZSS)] = clk[int(GnssSystem::GPS)];
      }
      out.chiSquare = chi2;
      out.degreesOfFreedom = n - nx;
      validate(out);
      return;
    }
  }
  out.status = SppStatus::NotConverged;
}

void SppSolver::computeDops(SppSolution& out) const {
  // Geometry-only DOPs in the local frame: rows (-cos el sin az, -cos el cos az, -sin el, 1).
  Eigen::Matrix4d N = Eigen::Matrix4d::Zero();
  int n = 0;
  for (const SppSatelliteResult& s : out.satellites) {
    if (!s.used) continue;
    const Eigen::Vector4d h(-std::cos(s.el_rad) * std::sin(s.az_rad), -std::cos(s.el_rad) * std::cos(s.az_rad),
                            -std::sin(s.el_rad), 1.0);
    N.noalias() += h * h.transpose();
    ++n;
  }
  out.dops = Dops{};
  if (n < 4) return;
  Eigen::FullPivLU<Eigen::Matrix4d> lu(N);
  if (!lu.isInvertible()) return;
  const Eigen::Matrix4d Q = lu.inverse();
  out.dops.gdop = std::sqrt(Q.trace());
  out.dops.pdop = std::sqrt(Q(0, 0) + Q(1, 1) + Q(2, 2));
  out.dops.hdop = std::sqrt(Q(0, 0) + Q(1, 1));
  out.dops.vdop = std::sqrt(Q(2, 2));
}

void SppSolver::validate(SppSolution& out) {
  if (opt_.residualTest && out.degreesOfFreedom > 0 && out.chiSquare > chiSquareLimits_.at(out.degreesOfFreedom)) {
    out.status = SppStatus::FailedResidualTest;
    computeDops(out);
    return;
  }
  computeDops(out);
  out.status = out.dops.gdop > 0.0 && out.dops.gdop <= opt_.maxGdop ? SppStatus::Ok : SppStatus::SingularGeometry;
  if (out.status == SppStatus::Ok && out.degreesOfFreedom < opt_.minRedundancy) out.status = SppStatus::NoRedundancy;
}

void SppSolver::runFaultExclusion(const GpsTime& time, const std::vector<SppMeasurement>& meas,
                                  const BroadcastIonosphere& iono, const Eigen::Vector3d& initial_m) {
  // Exclude one satellite at a time; keep the passing trial with the smallest residual RMS. When
  // none passes, fix the exclusion that lowers chi-square/dof most and try again.
  for (int round = 0; round < opt_.maxExclusions; ++round) {
    int bestIndex = -1;
    bool bestPasses = false;
    double bestScore = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < meas.size(); ++i) {
      if (excluded_[i] || !sol_.satellites[i].used) continue;
      excluded_[i] = 1;
      estimate(time, meas, iono, initial_m, trial_);
      excluded_[i] = 0;
      const bool passes = trial_.status == SppStatus::Ok && trial_.numSatellites >= 5;
      if (!passes && trial_.status != SppStatus::FailedResidualTest) continue;
      double score;
      if (passes) {
        double ss = 0.0;
        for (const SppSatelliteResult& s : trial_.satellites)
          if (s.used) ss += s.residual_m * s.residual_m;
        score = std::sqrt(ss / trial_.numSatellites);
      } else {
        score = trial_.chiSquare / std::max(trial_.degreesOfFreedom, 1);
      }
      if ((passes && !bestPasses) || (passes == bestPasses && score < bestScore)) {
        bestPasses = passes;
        bestScore = score;
        bestIndex = int(i);
        std::swap(best_, trial_);
      }
    }
    if (bestIndex < 0) return;  // nothing left to try: keep the failed solution
    excluded_[std::size_t(bestIndex)] = 1;
    excludedSats_.push_back(meas[std::size_t(bestIndex)].sat);
    sol_ = best_;  // copy-assignment reuses the vectors' storage
    sol_.excludedSatellites = excludedSats_;
    for (std::size_t i = 0; i < meas.size(); ++i) sol_.satellites[i].excluded = excluded_[i] != 0;
    if (bestPasses) return;
  }
}

}  // namespace gss::gnss
