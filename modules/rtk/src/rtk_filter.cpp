#include "gss/rtk/rtk_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Cholesky>

#include "gss/gnss/constants.h"
#include "gss/gnss/ephemeris_store.h"
#include "gss/gnss/geodesy.h"
#include "gss/rtk/sd_measurement.h"

namespace gss::rtk {

namespace {

int slotKey(gnss::SatId sat, int slot) { return sat.denseIndex() * kMaxFreqSlots + slot; }

/** Grows a workspace matrix to at least rows x cols (never shrinks: no churn). */
void reserveMatrix(Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() < rows || m.cols() < cols) m.resize(std::max(rows, m.rows()), std::max(cols, m.cols()));
}
void reserveVector(Eigen::VectorXd& v, Eigen::Index n) {
  if (v.size() < n) v.resize(n);
}

}  // namespace

bool RtkFilter::kalmanUpdate(Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::MatrixXd> P,
                             const Eigen::Ref<const Eigen::VectorXd>& v, const Eigen::Ref<const Eigen::MatrixXd>& H,
                             const Eigen::Ref<const Eigen::MatrixXd>& R, KalmanWorkspace& ws) {
  const Eigen::Index n = x.size(), m = v.size();
  reserveMatrix(ws.Y, m, n);
  reserveMatrix(ws.S, m, m);
  reserveVector(ws.z, m);
  reserveVector(ws.dx, n);
  Eigen::Ref<Eigen::MatrixXd> Y = ws.Y.topLeftCorner(m, n);
  Eigen::Ref<Eigen::MatrixXd> S = ws.S.topLeftCorner(m, m);
  Y.noalias() = H * P;  // H P (P symmetric)
  S = R;
  S.noalias() += Y * H.transpose();
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(S);  // in place
  if (llt.info() != Eigen::Success) return false;
  llt.matrixL().solveInPlace(Y);                   // Y = L^-1 H P
  Eigen::Ref<Eigen::VectorXd> z = ws.z.head(m);
  z = v;
  llt.matrixL().solveInPlace(z);                   // z = L^-1 v
  Eigen::Ref<Eigen::VectorXd> dx = ws.dx.head(n);
  dx.noalias() = Y.transpose() * z;                // K v = P H^T S^-1 v
  x += dx;
  P.noalias() -= Y.transpose() * Y;                // P - P H^T S^-1 H P
  return true;
}

RtkFilter::RtkFilter(const RtkOptions& opt, const MeasurementStore& store)
    : opt_(opt), store_(store), resolver_(opt),
      nBase_(opt.positionModel == PositionModel::Kinematic && opt.dynamics ? 6 : 3),
      stateOfKey_(std::size_t(gnss::kMaxSatIndex) * kMaxFreqSlots, -1),
      innovationLimits_(1.0 - opt.innovationTestAlpha) {
  ensureCapacity(nBase_ + 64);
}

int RtkFilter::biasIndex(gnss::SatId sat, int slot) const { return stateOfKey_[std::size_t(slotKey(sat, slot))]; }

void RtkFilter::ensureCapacity(int n) {
  if (x_.size() >= n) return;
  const int cap = std::max<int>(n, int(x_.size()) * 2);
  x_.conservativeResize(cap);
  P_.conservativeResize(cap, cap);
}

double RtkFilter::phaseVariance(const SatelliteRecord& s) const { return sdPhaseVariance_m2(opt_, s); }

bool RtkFilter::initialise(const EpochRecord& ep) {
  // A start (or restart) only from a position its residuals verified: with as many satellites as
  // unknowns an NLOS pseudorange moves the SPP by up to kilometres (severe preset, seed 1: the
  // backward pass started 1 km off, and phase biases initialised from that prediction kept it there).
  if (!ep.sppRedundant) return false;
  for (int i = nBase_; i < n_; ++i) stateOfKey_[std::size_t(slotKey(slotOfState_[std::size_t(i - nBase_)].sat,
                                                                    slotOfState_[std::size_t(i - nBase_)].slot))] = -1;
  slotOfState_.clear();
  n_ = nBase_;
  x_.head(n_).setZero();
  x_.head<3>() = ep.sppPosition_m;
  P_.topLeftCorner(n_, n_).setZero();
  for (int i = 0; i < 3; ++i) P_(i, i) = opt_.initialPosStd_m * opt_.initialPosStd_m;
  for (int i = 3; i < nBase_; ++i) P_(i, i) = opt_.initialVelStd_mps * opt_.initialVelStd_mps;
  initialised_ = true;
  consecutiveFixes_ = 0;
  epochsSinceInit_ = 0;
  return true;
}

void RtkFilter::predict(const EpochRecord& ep, double dt) {
  const double adt = std::fabs(dt);
  if (opt_.positionModel == PositionModel::Kinematic) {
    if (nBase_ == 6) {
      // x_p += dt x_v; P = F P F^T + Q with white-acceleration Q in local ENU.
      P_.block(0, 0, 3, n_) += dt * P_.block(3, 0, 3, n_);
      P_.block(0, 0, n_, 3) += dt * P_.block(0, 3, n_, 3);
      x_.head<3>() += dt * x_.segment<3>(3);
      if (opt_.velocityTimeConstantWithoutDoppler_s > 0 && !dopplerSeen_) {
        // Without Doppler rows the velocity is seen only through position changes, which NLOS code
        // through 3-6 satellites corrupts, and the prediction then runs away in the sparse epochs
        // after (Fujisawa degraded s13: 190 m vertical in 20 s): a Gauss-Markov velocity,
        // x_v <- phi x_v with phi = exp(-|dt| / tau), lets it decay instead (F = [I dt; 0 phi]).
        const double phi = std::exp(-adt / opt_.velocityTimeConstantWithoutDoppler_s);
        x_.segment<3>(3) *= phi;
        P_.block(3, 0, 3, n_) *= phi;
        P_.block(0, 3, n_, 3) *= phi;
      }
      const Eigen::Matrix3d Rt = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(x_.head<3>())).transpose();
      const Eigen::Vector3d q(opt_.accelNoiseH_mps2 * opt_.accelNoiseH_mps2, opt_.accelNoiseH_mps2 * opt_.accelNoiseH_mps2,
                              opt_.accelNoiseV_mps2 * opt_.accelNoiseV_mps2);
      const Eigen::Matrix3d Q = Rt * q.asDiagonal() * Rt.transpose();
      P_.block<3, 3>(0, 0) += Q * (adt * adt * adt / 3.0);
      P_.block<3, 3>(0, 3) += Q * (dt * adt / 2.0);
      P_.block<3, 3>(3, 0) += Q * (dt * adt / 2.0);
      P_.block<3, 3>(3, 3) += Q * adt;
      restartPositionIfVarianceLarge(ep);
    } else if (ep.sppOk) {
      // No dynamics: the position restarts from SPP every epoch (RTKLIB kinematic without dynamics).
      x_.head<3>() = ep.sppPosition_m;
      P_.block(0, 0, 3, n_).setZero();
      P_.block(0, 0, n_, 3).setZero();
      for (int i = 0; i < 3; ++i) P_(i, i) = opt_.initialPosStd_m * opt_.initialPosStd_m;
    }
  }
  const double qb = opt_.biasNoise_cyc * opt_.biasNoise_cyc * adt;
  for (int i = nBase_; i < n_; ++i) P_(i, i) += qb;
}

void RtkFilter::restartPositionIfVarianceLarge(const EpochRecord& ep) {
  // RTKLIB's udpos: a prediction whose sigma grew beyond what SPP gives is worth less than the SPP
  // (after an outage without Doppler, degraded Fujisawa s12: 40 m off at a 35-42 m sigma, held there
  // by 3 code DDs). The biases stay; their correlation with the old position is dropped.
  const double lim = opt_.resetPositionSigma_m;
  if (lim <= 0 || (dopplerSeen_ && opt_.resetPositionWithoutDopplerOnly) || !ep.sppRedundant) return;
  if (P_.topLeftCorner<3, 3>().trace() / 3.0 <= lim * lim) return;
  x_.head<3>() = ep.sppPosition_m;
  if (!ep.sppVelocity_mps.isZero()) x_.segment<3>(3) = ep.sppVelocity_mps;
  P_.block(0, 0, 6, n_).setZero();
  P_.block(0, 0, n_, 6).setZero();
  for (int i = 0; i < 3; ++i) P_(i, i) = lim * lim;
  for (int i = 3; i < 6; ++i) P_(i, i) = opt_.initialVelStd_mps * opt_.initialVelStd_mps;
  ++stats_.largeVarianceResets;
}

void RtkFilter::addState(int key, const BiasSlot& info, double value, double var) {
  ensureCapacity(n_ + 1);
  const int i = n_++;
  x_[i] = value;
  P_.row(i).head(n_).setZero();
  P_.col(i).head(n_).setZero();
  P_(i, i) = var;
  stateOfKey_[std::size_t(key)] = i;
  slotOfState_.push_back(info);
}

void RtkFilter::resetState(int i, double value, double var) {
  x_[i] = value;
  P_.row(i).head(n_).setZero();
  P_.col(i).head(n_).setZero();
  P_(i, i) = var;
  ++stats_.biasResets;
}

void RtkFilter::removeState(int i) {
  const int last = n_ - 1;
  BiasSlot& gone = slotOfState_[std::size_t(i - nBase_)];
  stateOfKey_[std::size_t(slotKey(gone.sat, gone.slot))] = -1;
  if (i != last) {
    x_[i] = x_[last];
    P_.row(i).head(n_) = P_.row(last).head(n_);
    P_.col(i).head(n_) = P_.col(last).head(n_);
    P_(i, i) = P_(last, last);
    gone = slotOfState_[std::size_t(last - nBase_)];
    stateOfKey_[std::size_t(slotKey(gone.sat, gone.slot))] = i;
  }
  slotOfState_.pop_back();
  --n_;
}

void RtkFilter::manageBiases(std::size_t e) {
  const double var0 = opt_.initialBiasStd_cyc * opt_.initialBiasStd_cyc;
  for (const SatelliteRecord* s = store_.begin(e); s != store_.end(e); ++s) {
    for (int f = 0; f < store_.numFrequencies; ++f) {
      const SlotObservation& o = s->slot[f];
      if (!o.hasPhase() || !o.hasCode() || o.arcId == 0) continue;
      const double b0 = sdInitialBias_cyc(*s, f);
      const int key = slotKey(s->sat, f);
      int i = stateOfKey_[std::size_t(key)];
      if (i < 0) {
        BiasSlot info;
        info.sat = s->sat;
        info.slot = uint8_t(f);
        info.arcId = o.arcId;
        addState(key, info, b0, var0);
        i = n_ - 1;
      } else if (slotOfState_[std::size_t(i - nBase_)].arcId != o.arcId || opt_.arMode == ArMode::Instantaneous) {
        resetState(i, b0, var0);
        slotOfState_[std::size_t(i - nBase_)].arcId = o.arcId;
        slotOfState_[std::size_t(i - nBase_)].lock = 0;
      }
      BiasSlot& b = slotOfState_[std::size_t(i - nBase_)];
      b.lastSeen = step_;
      b.resetNow = b.lock == 0;
      if (b.lock == 0) b.lockStart = lastTime_;
      ++b.lock;
    }
  }
  for (int i = n_ - 1; i >= nBase_; --i)
    if (step_ - slotOfState_[std::size_t(i - nBase_)].lastSeen > opt_.maxOutage_epochs) removeState(i);
}

double RtkFilter::codeRatio() const {
  // A fresh filter converges on code (RTKLIB's ratio); afterwards the position is carried by phase and
  // Doppler, and canyon code errors, correlated over tens of seconds, must not pull it (see options).
  // Without Doppler rows the velocity is seen only through position changes, and where slips cut the
  // arcs only code bounds the drift: a stronger code weight until the pass has seen Doppler.
  if (epochsSinceInit_ <= opt_.codeRatioInitEpochs) return opt_.codePhaseRatio;
  const double converged = !dopplerSeen_ && opt_.codePhaseRatioWithoutDoppler > 0 ? opt_.codePhaseRatioWithoutDoppler
                                                                                 : opt_.codePhaseRatioConverged;
  return std::max(opt_.codePhaseRatio, converged);
}

void RtkFilter::buildObservations(std::size_t e) {
  obs_.clear();
  const Eigen::Vector3d rx = x_.head<3>();
  const double eratio = codeRatio();
  for (const SatelliteRecord* s = store_.begin(e); s != store_.end(e); ++s) {
    const double range = gnss::geometricRangeSagnac_m(s->satPos_m, rx);
    const Eigen::Vector3d los = (s->satPos_m - rx) / (s->satPos_m - rx).norm();
    const double model = roverModel_m(*s, range);
    const double varPhase = phaseVariance(*s);
    for (int f = 0; f < store_.numFrequencies; ++f) {
      const SlotObservation& o = s->slot[f];
      const int state = stateOfKey_[std::size_t(slotKey(s->sat, f))];
      if (!o.hasPhase() || !o.hasCode() || state < 0) continue;
      SdObs d;
      d.sat = s->sat;
      d.el_rad = s->el_rad;
      d.slot = f;
      d.state = state;
      d.lambda_m = s->wavelength_m(f);
      const SdResidual y = sdResidual(*s, f, model);  // shared with the graph builder
      d.phase_m = y.phase_m;
      d.code_m = y.code_m;
      d.initialBias_cyc = sdInitialBias_cyc(*s, f);
      d.varPhase_m2 = varPhase;
      d.varCode_m2 = varPhase * eratio * eratio;
      d.los = los;
      if (f == 0 && nBase_ == 6 && opt_.dopplerSigma_mps > 0 && o.roverDoppler_Hz != 0) {
        d.doppler_mps = roverRangeRate_mps(*s, rx, los);  // shared with the graph builder
        const double sn = std::max(std::sin(double(s->el_rad)), 0.05);
        d.varDoppler_m2 = opt_.dopplerSigma_mps * opt_.dopplerSigma_mps * 0.5 * (1.0 + 1.0 / (sn * sn));
        dopplerSeen_ = true;
      }
      obs_.push_back(d);
    }
  }
}

double RtkFilter::phaseInnovationVariance_m2(int i, int ref) const {
  // v = (Phi_i - lambda_i b_i) - (Phi_r - lambda_r b_r), Phi = measured - rho(x): h = [e_i - e_r,
  // -lambda_i at b_i, +lambda_r at b_r] (e: the line of sight, d rho / dx = -e).
  const SdObs &d = obs_[std::size_t(i)], &r = obs_[std::size_t(ref)];
  const Eigen::Vector3d hx = d.los - r.los;
  const int bi = d.state, br = r.state;
  const double li = d.lambda_m, lr = r.lambda_m;
  const double hPh = hx.dot(P_.topLeftCorner<3, 3>() * hx) + li * li * P_(bi, bi) + lr * lr * P_(br, br) -
                     2.0 * li * hx.dot(P_.block<3, 1>(0, bi)) + 2.0 * lr * hx.dot(P_.block<3, 1>(0, br)) -
                     2.0 * li * lr * P_(bi, br);
  return std::max(hPh, 0.0) + d.varPhase_m2 + r.varPhase_m2;
}

void RtkFilter::buildRows() {
  rows_.clear();
  // Group by (system, slot); reference = highest elevation among biases not reset this epoch.
  for (int sys = 0; sys < gnss::kNumSystems; ++sys) {
    for (int f = 0; f < store_.numFrequencies; ++f) {
      int ref = -1, refAny = -1;
      for (int i = 0; i < int(obs_.size()); ++i) {
        const SdObs& d = obs_[std::size_t(i)];
        if (int(d.sat.sys) != sys || d.slot != f) continue;
        if (refAny < 0 || d.el_rad > obs_[std::size_t(refAny)].el_rad) refAny = i;
        if (!slotOfState_[std::size_t(d.state - nBase_)].resetNow &&
            (ref < 0 || d.el_rad > obs_[std::size_t(ref)].el_rad))
          ref = i;
      }
      if (ref < 0) ref = refAny;
      if (ref < 0) continue;
      const SdObs& r = obs_[std::size_t(ref)];
      for (int pass = 0; pass < 2; ++pass) {
        const bool phase = pass == 0;
        for (int i = 0; i < int(obs_.size()); ++i) {
          const SdObs& d = obs_[std::size_t(i)];
          if (i == ref || int(d.sat.sys) != sys || d.slot != f) continue;
          Row row;
          row.obs = i;
          row.ref = ref;
          row.phase = phase;
          row.innovation = phase ? (d.phase_m - d.lambda_m * x_[d.state]) - (r.phase_m - r.lambda_m * x_[r.state])
                                 : d.code_m - r.code_m;
          double gate = phase ? opt_.maxInnovationPhase_m : opt_.maxInnovationCode_m;
          if (!phase && gate > 0 && opt_.codeGatePositionSigmas > 0) {
            const Eigen::Vector3d h = d.los - r.los;
            const double predicted_m = std::sqrt(std::max(0.0, h.dot(P_.topLeftCorner<3, 3>() * h)));
            gate = std::max(gate, opt_.codeGatePositionSigmas * predicted_m);
          }
          row.rejected = (gate > 0 && std::fabs(row.innovation) > gate) ||
                         (!phase && !codeExcluded_.empty() && codeExcluded_[std::size_t(i)]) ||
                         (phase && opt_.phaseGateSigmas > 0 &&
                          row.innovation * row.innovation >
                              opt_.phaseGateSigmas * opt_.phaseGateSigmas * phaseInnovationVariance_m2(i, ref));
          if (row.rejected) ++(phase ? stats_.rejectedPhase : stats_.rejectedCode);
          rows_.push_back(row);
        }
      }
    }
  }
  buildDopplerRows();
}

void RtkFilter::buildDopplerRows() {
  // One receiver clock drift for all systems: one reference (highest elevation) over all of them.
  int ref = -1;
  for (int i = 0; i < int(obs_.size()); ++i)
    if (obs_[std::size_t(i)].varDoppler_m2 > 0 && (ref < 0 || obs_[std::size_t(i)].el_rad > obs_[std::size_t(ref)].el_rad))
      ref = i;
  if (ref < 0) return;
  const SdObs& r = obs_[std::size_t(ref)];
  for (int i = 0; i < int(obs_.size()); ++i) {
    const SdObs& d = obs_[std::size_t(i)];
    if (i == ref || d.varDoppler_m2 <= 0) continue;
    Row row;
    row.obs = i;
    row.ref = ref;
    row.phase = false;
    row.doppler = true;
    // y_i - y_ref = -(e_i - e_ref).v_r
    row.innovation = (d.doppler_mps - r.doppler_mps) + (d.los - r.los).dot(x_.segment<3>(3));
    row.rejected = !dopplerExcluded_.empty() && dopplerExcluded_[std::size_t(i)];
    rows_.push_back(row);
  }
}

void RtkFilter::initBiasesFromPrediction() {
  if (!opt_.biasInitFromPrediction) return;
  for (const SdObs& d : obs_) {
    if (!slotOfState_[std::size_t(d.state - nBase_)].resetNow) continue;
    int ref = -1;
    for (int j = 0; j < int(obs_.size()); ++j) {
      const SdObs& r = obs_[std::size_t(j)];
      if (r.sat.sys != d.sat.sys || r.slot != d.slot || slotOfState_[std::size_t(r.state - nBase_)].resetNow) continue;
      if (ref < 0 || r.el_rad > obs_[std::size_t(ref)].el_rad) ref = j;
    }
    if (ref < 0) continue;
    const SdObs& r = obs_[std::size_t(ref)];
    // Zero DD phase innovation: (y_i - lambda_i B_i) - (y_ref - lambda_ref B_ref) = 0.
    x_[d.state] = (d.phase_m - (r.phase_m - r.lambda_m * x_[r.state])) / d.lambda_m;
  }
}

void RtkFilter::scaleWeightsFromInnovations(int m) {
  if (!opt_.adaptiveWeights) return;
  auto H = H_.topLeftCorner(m, n_);
  auto R = R_.topLeftCorner(m, m);
  reserveMatrix(HP_, m, n_);
  auto HP = HP_.topLeftCorner(m, n_);
  HP.noalias() = H * P_.topLeftCorner(n_, n_);
  // Per type (0 phase, 1 code, 2 Doppler): sum of v^2 - h P h^T and of R_jj.
  double excess[3] = {0, 0, 0}, model[3] = {0, 0, 0};
  int count[3] = {0, 0, 0};
  auto typeOf = [](const Row& r) { return r.phase ? 0 : r.doppler ? 2 : 1; };
  int j = 0;
  for (const Row& row : rows_) {
    if (row.rejected) continue;
    const int t = typeOf(row);
    excess[t] += v_[j] * v_[j] - HP.row(j).dot(H.row(j));
    model[t] += R(j, j);
    ++count[t];
    ++j;
  }
  double f[3];
  for (int t = 0; t < 3; ++t)
    f[t] = count[t] >= 3 && model[t] > 0 ? std::clamp(excess[t] / model[t], 1.0, opt_.adaptiveMaxFactor) : 1.0;
  // R_jk *= sqrt(f_j f_k): a congruence with a positive diagonal, R stays positive definite.
  j = 0;
  for (const Row& a : rows_) {
    if (a.rejected) continue;
    int k = 0;
    for (const Row& b : rows_) {
      if (b.rejected) continue;
      if (R(j, k) != 0) R(j, k) *= std::sqrt(f[typeOf(a)] * f[typeOf(b)]);
      ++k;
    }
    ++j;
  }
}

void RtkFilter::inflateOutlyingRows(int m) {
  if (opt_.codeRobustK <= 0) return;
  auto H = H_.topLeftCorner(m, n_);
  auto R = R_.topLeftCorner(m, m);
  const auto Pb = P_.topLeftCorner(nBase_, nBase_);
  int j = 0;
  for (const Row& row : rows_) {
    if (row.rejected) continue;
    if (!row.phase) {
      // Code and Doppler rows touch only position / velocity: S_jj = h P_bb h^T + R_jj.
      const Eigen::RowVectorXd h = H.row(j).head(nBase_);
      const double S = (h * Pb * h.transpose())(0, 0) + R(j, j);
      const double lim = opt_.codeRobustK * std::sqrt(std::max(S, 1e-12));
      if (std::fabs(v_[j]) > lim) {
        const double sf = std::fabs(v_[j]) / lim;  // scales the variance by sf^2, keeping R positive definite
        R.row(j) *= sf;
        R.col(j) *= sf;
      }
    }
    ++j;
  }
}

bool RtkFilter::update(TrajectoryEpoch& te, FilterTrajectory& out) {
  int m = 0;
  for (const Row& r : rows_) m += !r.rejected;
  te.firstDd = uint32_t(out.dds.size());
  if (m == 0) return false;
  reserveMatrix(H_, m, n_);
  reserveMatrix(R_, m, m);
  reserveVector(v_, m);
  auto H = H_.topLeftCorner(m, n_);
  auto R = R_.topLeftCorner(m, m);
  H.setZero();
  R.setZero();
  int j = 0;
  for (const Row& row : rows_) {
    if (row.rejected) continue;
    const SdObs &d = obs_[std::size_t(row.obs)], &r = obs_[std::size_t(row.ref)];
    if (row.doppler) H.block<1, 3>(j, 3) = -(d.los - r.los).transpose();
    else H.block<1, 3>(j, 0) = -(d.los - r.los).transpose();
    if (row.phase) {
      H(j, d.state) = d.lambda_m;
      H(j, r.state) = -r.lambda_m;
    }
    v_[j] = row.innovation;
    R(j, j) = row.phase ? d.varPhase_m2 : row.doppler ? d.varDoppler_m2 : d.varCode_m2;
    ++j;
  }
  // Correlation through the common reference: every pair of rows of one group and type shares
  // the reference's SD variance (the D R_sd D^T structure of eq. 8).
  j = 0;
  for (std::size_t a = 0; a < rows_.size(); ++a) {
    if (rows_[a].rejected) continue;
    const SdObs& ra = obs_[std::size_t(rows_[a].ref)];
    const double vr = rows_[a].phase ? ra.varPhase_m2 : rows_[a].doppler ? ra.varDoppler_m2 : ra.varCode_m2;
    int k = j;
    for (std::size_t b = a; b < rows_.size(); ++b) {
      if (rows_[b].rejected) continue;
      if (rows_[b].ref == rows_[a].ref && rows_[b].phase == rows_[a].phase && rows_[b].doppler == rows_[a].doppler) {
        R(j, k) += vr;
        if (k != j) R(k, j) += vr;
      }
      ++k;
    }
    ++j;
  }
  scaleWeightsFromInnovations(m);
  inflateOutlyingRows(m);
  if (!kalmanUpdate(x_.head(n_), P_.topLeftCorner(n_, n_), v_.head(m), H, R, ws_)) return false;
  // Record the DDs with pre- and post-fit residuals (post = v - H dx).
  j = 0;
  for (const Row& row : rows_) {
    DdRecord rec;
    rec.sat = obs_[std::size_t(row.obs)].sat;
    rec.ref = obs_[std::size_t(row.ref)].sat;
    rec.slot = uint8_t(obs_[std::size_t(row.obs)].slot);
    rec.phase = row.phase;
    rec.doppler = row.doppler;
    rec.rejected = row.rejected;
    rec.innovation_m = float(row.innovation);
    if (!row.rejected) {
      rec.residual_m = float(row.innovation - H.row(j).dot(ws_.dx.head(n_)));
      rec.sigma_m = float(std::sqrt(R(j, j)));  // kalmanUpdate leaves R as it was
      ++j;
    } else {
      const SdObs &d = obs_[std::size_t(row.obs)], &r = obs_[std::size_t(row.ref)];
      rec.sigma_m = float(row.phase    ? std::sqrt(d.varPhase_m2 + r.varPhase_m2)
                          : row.doppler ? std::sqrt(d.varDoppler_m2 + r.varDoppler_m2)
                                        : std::sqrt(d.varCode_m2 + r.varCode_m2));
    }
    out.dds.push_back(rec);
  }
  te.numDd = uint16_t(out.dds.size() - te.firstDd);
  return true;
}

int RtkFilter::worstPostfit(const TrajectoryEpoch& te, const FilterTrajectory& out, bool dopplerOnly) const {
  if (opt_.postfitSigmaFactor <= 0) return -1;
  int worst = -1;
  double worstRatio = opt_.postfitSigmaFactor;
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const Row& r = rows_[k];
    if (r.rejected || (dopplerOnly && !r.doppler)) continue;
    const SdObs &d = obs_[std::size_t(r.obs)], &ref = obs_[std::size_t(r.ref)];
    const double var = r.phase     ? d.varPhase_m2 + ref.varPhase_m2
                       : r.doppler ? d.varDoppler_m2 + ref.varDoppler_m2
                                   : d.varCode_m2 + ref.varCode_m2;
    const double ratio = std::fabs(out.dds[te.firstDd + k].residual_m) / std::sqrt(var);
    if (ratio > worstRatio) {
      worstRatio = ratio;
      worst = int(k);
    }
  }
  return worst;
}

int RtkFilter::worstInnovation() {
  if (opt_.innovationTestAlpha <= 0) return -1;
  int m = 0;
  for (const Row& r : rows_) m += !r.rejected;
  // One row alone is an epoch the gates and the prediction judge; removing it leaves nothing.
  const double nis = ws_.z.head(m).squaredNorm();
  if (m < 2 || nis <= innovationLimits_.at(m)) return -1;
  // Data snooping on the innovations: the candidate whose rows, left free, lower v^T S^-1 v the
  // most, T_g = u_g^T [(S^-1)_gg]^-1 u_g with u = S^-1 v (one row: Baarda's w^2). A satellite's
  // phase rows of every slot are one candidate: an NLOS onset or a position error moves them by
  // the same metres, so freeing one slot leaves the other as inconsistent (and with little
  // redundancy the single-row statistics of all phase rows are nearly equal: no row is
  // identified). Code rows are candidates one by one; Doppler rows are none (with their cm/s
  // sigmas a velocity prediction that is off after a gap gives every one a large w; they have
  // their own inflation). S = L L^T from the update: S^-1 = L^-T L^-1, S^-1 v = L^-T (L^-1 v).
  const auto L = ws_.S.topLeftCorner(m, m).triangularView<Eigen::Lower>();
  reserveMatrix(inverseFactor_, m, m);
  reserveMatrix(inverseS_, m, m);
  reserveVector(snooping_, m);
  auto Linv = inverseFactor_.topLeftCorner(m, m);
  Linv.setIdentity();
  L.solveInPlace(Linv);
  auto Sinv = inverseS_.topLeftCorner(m, m);
  Sinv.noalias() = Linv.transpose() * Linv;
  auto u = snooping_.head(m);
  u = ws_.z.head(m);
  L.transpose().solveInPlace(u);
  // Row j of the update for every row of rows_ (-1: rejected).
  updateRow_.assign(rows_.size(), -1);
  for (int j = 0, k = 0; k < int(rows_.size()); ++k)
    if (!rows_[std::size_t(k)].rejected) updateRow_[std::size_t(k)] = j++;
  int worst = -1;
  double worstT = -1;
  for (int k = 0; k < int(rows_.size()); ++k) {
    const Row& r = rows_[std::size_t(k)];
    const int j = updateRow_[std::size_t(k)];
    if (j < 0 || r.doppler) continue;
    double t = u[j] * u[j] / Sinv(j, j);
    if (r.phase) {
      // The satellite's phase rows, once (at its first one).
      const gnss::SatId sat = obs_[std::size_t(r.obs)].sat;
      bool first = true;
      int second = -1;
      for (int q = 0; q < int(rows_.size()); ++q) {
        const Row& o = rows_[std::size_t(q)];
        if (q == k || updateRow_[std::size_t(q)] < 0 || !o.phase || !(obs_[std::size_t(o.obs)].sat == sat)) continue;
        if (q < k) first = false;
        else if (second < 0) second = updateRow_[std::size_t(q)];
      }
      if (!first) continue;
      if (second >= 0) {  // two slots (a third is rare and is tested with the next removal)
        Eigen::Matrix2d B;
        B << Sinv(j, j), Sinv(j, second), Sinv(second, j), Sinv(second, second);
        const Eigen::Vector2d ug(u[j], u[second]);
        t = ug.dot(B.ldlt().solve(ug));
      }
    }
    if (t > worstT) {
      worstT = t;
      worst = k;
    }
  }
  return worst;
}

void RtkFilter::updateWithPostfitTest(TrajectoryEpoch& te, FilterTrajectory& out, bool& ok) {
  reserveVector(xBackup_, n_);
  reserveMatrix(PBackup_, n_, n_);
  xBackup_.head(n_) = x_.head(n_);
  PBackup_.topLeftCorner(n_, n_) = P_.topLeftCorner(n_, n_);
  codeExcluded_.assign(obs_.size(), 0);
  dopplerExcluded_.assign(obs_.size(), 0);
  for (int attempt = 0;; ++attempt) {
    out.dds.resize(te.firstDd);
    buildRows();
    ok = update(te, out);
    if (!ok || attempt >= opt_.maxPostfitResets) return;
    // Doppler rows by the post-fit test first (the velocity has the redundancy of every Doppler
    // row, so a row's own sigma is the right scale, and they are no candidates of the innovation
    // test), then the innovation test of the whole update, then the post-fit test of every row.
    int bad = opt_.innovationTestAlpha > 0 ? worstPostfit(te, out, true) : -1;
    const bool byInnovationTest = bad < 0 && (bad = worstInnovation()) >= 0;
    if (byInnovationTest) ++stats_.innovationTestRemovals;
    else if (bad < 0) bad = worstPostfit(te, out, false);
    if (bad < 0) return;
    // Undo the update, remove the offender, and repeat: a phase DD restarts its satellite's bias
    // (a slip the detectors missed), a code DD is dropped for this epoch (multipath, NLOS).
    x_.head(n_) = xBackup_.head(n_);
    P_.topLeftCorner(n_, n_) = PBackup_.topLeftCorner(n_, n_);
    const Row& row = rows_[std::size_t(bad)];
    if (row.doppler) {
      dopplerExcluded_[std::size_t(row.obs)] = 1;
      continue;
    }
    if (!row.phase) {
      codeExcluded_[std::size_t(row.obs)] = 1;
      ++stats_.postfitCodeRejections;
      continue;
    }
    // The innovation test frees the satellite's phase rows of every slot together (see worstInnovation).
    const gnss::SatId sat = obs_[std::size_t(row.obs)].sat;
    for (const Row& r : rows_)
      if (&r == &row || (byInnovationTest && r.phase && !r.rejected && obs_[std::size_t(r.obs)].sat == sat))
        restartBias(obs_[std::size_t(r.obs)], obs_[std::size_t(r.ref)]);
  }
}

void RtkFilter::restartBias(const SdObs& d, const SdObs& ref) {
  // A restart from the predicted geometry keeps the row inside the phase gate (see initBiasesFromPrediction).
  const double b0 = opt_.biasInitFromPrediction ? (d.phase_m - (ref.phase_m - ref.lambda_m * x_[ref.state])) / d.lambda_m
                                                : d.initialBias_cyc;
  resetState(d.state, b0, opt_.initialBiasStd_cyc * opt_.initialBiasStd_cyc);
  xBackup_[d.state] = x_[d.state];
  PBackup_.row(d.state).head(n_) = P_.row(d.state).head(n_);
  PBackup_.col(d.state).head(n_) = P_.col(d.state).head(n_);
  BiasSlot& b = slotOfState_[std::size_t(d.state - nBase_)];
  b.lock = 1;
  b.lockStart = lastTime_;
  b.resetNow = true;
  ++stats_.postfitResets;
}

void RtkFilter::holdAmbiguities(const ArResult& ar) {
  const int m = int(ar.ambiguities.size());
  reserveMatrix(H_, m, n_);
  reserveMatrix(R_, m, m);
  reserveVector(v_, m);
  auto H = H_.topLeftCorner(m, n_);
  auto R = R_.topLeftCorner(m, m);
  H.setZero();
  R.setZero();
  for (int j = 0; j < m; ++j) {
    const int s = cands_[std::size_t(ar.ambiguities[std::size_t(j)].sat)].stateIndex;
    const int r = cands_[std::size_t(ar.ambiguities[std::size_t(j)].ref)].stateIndex;
    H(j, s) = 1.0;
    H(j, r) = -1.0;
    v_[j] = ar.integers[j] - (x_[s] - x_[r]);
    R(j, j) = opt_.holdVariance_cyc2;
  }
  if (kalmanUpdate(x_.head(n_), P_.topLeftCorner(n_, n_), v_.head(m), H, R, ws_)) ++stats_.holds;
}

bool RtkFilter::acceptFix(const Eigen::Ref<const Eigen::VectorXd>& dxFixed, gnss::SatId& offender) {
  const double k = opt_.arFixedResidualSigmaFactor;
  const Eigen::Vector3d dr = dxFixed.head<3>();
  double worst = k;
  bool ok = true;
  offender = gnss::SatId{};  // none: only code rows fail (the resolver then drops by elevation)
  for (std::size_t q = 0; q < rows_.size(); ++q) {
    const Row& row = rows_[q];
    if (row.rejected || row.doppler) continue;
    const SdObs &d = obs_[std::size_t(row.obs)], &r = obs_[std::size_t(row.ref)];
    const DdRecord& rec = fixCheckDds_[q];
    // h = [-(e_d - e_r)^T, lambda_d, -lambda_r] on (position, B_d, B_r); res_fix = res - h dx.
    double res = rec.residual_m + (d.los - r.los).dot(dr);
    if (row.phase) res -= d.lambda_m * dxFixed[d.state] - r.lambda_m * dxFixed[r.state];
    const double ratio = std::fabs(res) / double(rec.sigma_m);
    if (ratio <= k) continue;
    ok = false;
    if (row.phase && ratio > worst) {
      worst = ratio;
      offender = d.sat;
    }
  }
  return ok;
}

void RtkFilter::resolveAmbiguities(std::size_t e, TrajectoryEpoch& te, FilterTrajectory& out) {
  (void)e;
  te.firstFix = uint32_t(out.fixes.size());
  if (opt_.arMode == ArMode::Off) return;
  const double posVar = P_.topLeftCorner<3, 3>().trace() / 3.0;
  if (posVar > opt_.arMaxPosVariance_m2) {
    consecutiveFixes_ = 0;
    return;
  }
  // Candidates: biases with an accepted phase DD (as member or reference), locked long enough,
  // high enough, and not GLONASS unless enabled.
  cands_.clear();
  std::vector<char>& used = usedObs_;
  used.assign(obs_.size(), 0);
  for (const Row& r : rows_)
    if (r.phase && !r.rejected) used[std::size_t(r.obs)] = used[std::size_t(r.ref)] = 1;
  for (std::size_t i = 0; i < obs_.size(); ++i) {
    const SdObs& d = obs_[i];
    const BiasSlot& b = slotOfState_[std::size_t(d.state - nBase_)];
    if (!used[i] || b.lock < opt_.minLockForAr || d.el_rad < opt_.arElevationMask_rad) continue;
    if (d.sat.sys == gnss::GnssSystem::GLONASS && !opt_.glonassAr) continue;
    const bool young = std::fabs(lastTime_ - b.lockStart) < opt_.arSmallSetMinLock_s;
    cands_.push_back({d.sat, uint8_t(d.slot), d.state, d.el_rad, b.arcId, young});
  }
  fixCheckDds_ = out.dds.data() + te.firstDd;
  const ArResult& ar = resolver_.resolve(cands_, x_.head(n_), P_.topLeftCorner(n_, n_),
                                         opt_.arFixedResidualSigmaFactor > 0 ? this : nullptr);
  stats_.fixResidualExclusions += std::size_t(ar.residualExclusions);
  stats_.arAttempts += std::size_t(ar.attempts);
  te.ratio = float(std::min(ar.ratio, 999.9));
  if (!ar.fixed) {
    consecutiveFixes_ = 0;
    return;
  }
  te.status = EpochStatus::Fixed;
  for (int k = 0; k < 3; ++k) te.fixedPos_m[k] = ar.position_m[k];
  packCovariance(ar.covariance_m2, te.fixedCov_m2);
  for (std::size_t j = 0; j < ar.ambiguities.size(); ++j) {
    const ArCandidate &s = cands_[std::size_t(ar.ambiguities[j].sat)], &r = cands_[std::size_t(ar.ambiguities[j].ref)];
    out.fixes.push_back({s.sat, r.sat, s.slot, int32_t(std::lround(ar.integers[Eigen::Index(j)])), s.arcId, r.arcId});
  }
  te.numFix = uint16_t(out.fixes.size() - te.firstFix);
  te.numFixedAmb = uint8_t(std::min<std::size_t>(255, ar.ambiguities.size()));
  ++consecutiveFixes_;
  if (opt_.arMode == ArMode::FixAndHold && consecutiveFixes_ >= opt_.minFixForHold &&
      (opt_.holdPartialFixes || ar.excludedSatellites == 0))
    holdAmbiguities(ar);
}

void RtkFilter::process(std::size_t e, FilterTrajectory& out) {
  const EpochRecord& ep = store_.epoch(e);
  ++stats_.epochs;
  TrajectoryEpoch te;
  te.time = ep.solutionTime;
  te.storeEpoch = uint32_t(e);
  te.firstDd = uint32_t(out.dds.size());
  te.firstFix = uint32_t(out.fixes.size());
  te.firstBias = uint32_t(out.biases.size());
  if (!initialised_) {
    if (!initialise(ep)) {
      ++stats_.noSolution;
      out.epochs.push_back(te);
      return;
    }
  } else {
    predict(ep, ep.solutionTime - lastTime_);
  }
  lastTime_ = ep.solutionTime;
  ++step_;
  ++epochsSinceInit_;
  manageBiases(e);
  buildObservations(e);
  initBiasesFromPrediction();
  bool ok = false;
  const std::size_t gatedBefore = stats_.rejectedCode;
  updateWithPostfitTest(te, out, ok);
  if (!ok && opt_.resetWhenLost && stats_.rejectedCode > gatedBefore && initialise(ep)) {
    // Every DD gated: the prediction drifted away (RtkOptions::resetWhenLost). Restart from SPP.
    ++stats_.lostResets;
    manageBiases(e);
    buildObservations(e);
    initBiasesFromPrediction();
    updateWithPostfitTest(te, out, ok);
  }
  int phaseRows = 0;
  for (const Row& r : rows_) phaseRows += r.phase;
  te.phaseDds = uint8_t(std::min(phaseRows, 255));
  if (ok) {
    te.status = EpochStatus::Float;
    ++stats_.floatEpochs;
    // Satellites with an accepted phase DD.
    int ns = 0;
    for (std::size_t i = 0; i < obs_.size(); ++i) {
      bool usedPhase = false;
      for (const Row& r : rows_)
        if (r.phase && !r.rejected && (r.obs == int(i) || r.ref == int(i))) usedPhase = true;
      bool firstOfSat = true;
      for (std::size_t k = 0; k < i; ++k)
        if (obs_[k].sat == obs_[i].sat) firstOfSat = false;
      ns += usedPhase && firstOfSat;
    }
    te.numSats = uint8_t(std::min(ns, 255));
    for (int k = 0; k < 3; ++k) te.floatPos_m[k] = x_[k];
    packCovariance(P_.topLeftCorner<3, 3>(), te.floatCov_m2);
    if (nBase_ == 6) te.setFloatVelocity(x_.segment<3>(3), P_.block<3, 3>(3, 3), P_.block<3, 3>(0, 3));
    resolveAmbiguities(e, te, out);
    if (te.status == EpochStatus::Fixed) ++stats_.fixedEpochs;
  } else {
    ++stats_.noSolution;
    consecutiveFixes_ = 0;
  }
  for (int i = nBase_; i < n_; ++i)
    out.biases.push_back({slotOfState_[std::size_t(i - nBase_)].arcId, x_[i], float(std::sqrt(std::max(0.0, P_(i, i))))});
  te.numBias = uint16_t(out.biases.size() - te.firstBias);
  if (detail_ == TrajectoryDetail::Summary) {
    out.dds.resize(te.firstDd);
    out.fixes.resize(te.firstFix);
    out.biases.resize(te.firstBias);
    te.numDd = te.numFix = te.numBias = 0;
  } else if (detail_ == TrajectoryDetail::Graph) {
    keepGraphDetails(te, out);
  }
  out.epochs.push_back(te);
}

void RtkFilter::keepGraphDetails(TrajectoryEpoch& te, FilterTrajectory& out) {
  // Rejected phase/code DDs stay (they mark the SDs the graph starts without), compacted in place.
  uint32_t kept = te.firstDd;
  for (uint32_t k = te.firstDd; k < te.firstDd + te.numDd; ++k)
    if (out.dds[k].rejected && !out.dds[k].doppler) out.dds[kept++] = out.dds[k];
  out.dds.resize(kept);
  te.numDd = uint16_t(kept - te.firstDd);
  // Fixed DD integers: the first epoch of each (arc, reference arc, integer), the hypotheses the
  // graph tests against its own solution.
  uint32_t keptFix = te.firstFix;
  for (uint32_t k = te.firstFix; k < te.firstFix + te.numFix; ++k) {
    const FixedAmbiguity& f = out.fixes[k];
    const auto [it, inserted] = keptFixes_.try_emplace(uint64_t(f.arcId) << 32 | f.refArcId, f.value_cyc);
    if (!inserted && it->second == f.value_cyc) continue;
    it->second = f.value_cyc;
    out.fixes[keptFix++] = f;
  }
  out.fixes.resize(keptFix);
  te.numFix = uint16_t(keptFix - te.firstFix);
  // This epoch's bias states replace their arcs' records when more converged (strictly smaller
  // sigma: the first of equals stays, as a scan of per-epoch records would pick); an arc seen for
  // the first time moves its record down behind the existing ones, so one record per arc remains.
  constexpr uint32_t kNone = UINT32_MAX;
  const std::size_t epochEnd = out.biases.size();
  std::size_t end = te.firstBias;
  for (std::size_t k = te.firstBias; k < epochEnd; ++k) {
    const BiasRecord b = out.biases[k];
    if (b.arcId >= arcBias_.size()) arcBias_.resize(std::max<std::size_t>(b.arcId + 1, 2 * arcBias_.size()), kNone);
    uint32_t& record = arcBias_[b.arcId];
    if (record == kNone) {
      out.biases[end] = b;
      record = uint32_t(end++);
    } else if (b.std_cyc < out.biases[record].std_cyc) {
      out.biases[record] = b;
    }
  }
  out.biases.resize(end);
  te.firstBias = 0;
  te.numBias = 0;
}

}  // namespace gss::rtk
