#include "gss/sim/receiver_simulator.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/signal.h"

namespace gss::sim {

namespace {

using gnss::kSpeedOfLight_mps;

/** sqrt((1 + 1/sin^2 el) / 2): 1 at zenith, 2.9 at 15 deg, 8.1 at 5 deg. */
double elevationFactor(double el_rad) {
  const double s = std::max(std::sin(el_rad), 0.05);
  return std::sqrt(0.5 * (1.0 + 1.0 / (s * s)));
}

/** Klobuchar obliquity factor F = 1 + 16 (0.53 - E)^3, E in semicircles (IS-GPS-200 20.3.3.5.2.5). */
double ionoObliquity(double el_rad) {
  const double e = el_rad / gnss::kPi;
  return 1.0 + 16.0 * std::pow(0.53 - e, 3);
}

}  // namespace

std::size_t SignalSet::maxPerSystem() const {
  std::size_t m = 1;
  for (const auto& c : codes) m = std::max(m, c.size());
  return m;
}

ReceiverSimulator::ReceiverSimulator(const gnss::EphemerisStore& eph, const SignalSet& signals,
                                     const AtmosphereSettings& atmo, const Eigen::Vector3d& baseEcef_m,
                                     const ReceiverSettings& settings, uint64_t seed, uint64_t receiverId)
    : eph_(eph),
      signals_(signals),
      atmo_(atmo),
      base_m_(baseEcef_m),
      s_(settings),
      noiseRng_(seed, receiverId * 16 + 1),
      faultRng_(seed, receiverId * 16 + 2),
      ambRng_(seed, receiverId * 16 + 3),
      glonassNoiseRng_(seed, receiverId * 16 + 4),
      glonassAmbRng_(seed, receiverId * 16 + 5),
      clockOffset_s_(settings.clock.offset_s),
      clockDrift_sps_(settings.clock.drift_sps) {
  baseEnu_ = gnss::ecefToEnuRotation(gnss::ecefToGeodetic(baseEcef_m));
  gnss::IonoParameters ip = eph.iono();
  if (!ip.hasGpsKlobuchar) {  // the same default set the nominal constellation writes
    ip.hasGpsKlobuchar = true;
    ip.gpsAlpha = {1.1176e-08, 1.4901e-08, -5.9605e-08, -1.1921e-07};
    ip.gpsBeta = {9.0112e+04, 1.6384e+04, -1.9661e+05, -6.5536e+04};
  }
  iono_ = gnss::BroadcastIonosphere(ip);
  glonassChannel_.assign(std::size_t(gnss::kMaxSatIndex), 0);
  for (const gnss::SatId& sat : eph.satellites()) {
    if (!(signals.systems & gnss::systemBit(sat.sys)) || signals.codes[std::size_t(sat.sys)].empty()) continue;
    if (sat.sys == gnss::GnssSystem::GLONASS) {  // FDMA: no channel, no frequency
      const std::optional<int> k = eph.glonassChannel(sat);
      if (!k) continue;
      glonassChannel_[std::size_t(sat.denseIndex())] = int8_t(*k);
    }
    candidates_.push_back(sat);
  }
  std::sort(candidates_.begin(), candidates_.end());
  slotsPerSat_ = signals.maxPerSystem();
  arcs_.resize(std::size_t(gnss::kMaxSatIndex) * slotsPerSat_);
  sats_.resize(std::size_t(gnss::kMaxSatIndex));
}

double ReceiverSimulator::gradientDistance_m(const Eigen::Vector3d& rxEcef) const {
  const Eigen::Vector3d enu = baseEnu_ * (rxEcef - base_m_);
  // Signed distance along the gradient direction: residuals grow linearly with the baseline.
  return enu.x() * std::sin(atmo_.gradientAzimuth_rad) + enu.y() * std::cos(atmo_.gradientAzimuth_rad);
}

double ReceiverSimulator::ionosphere_m(gnss::GnssSystem sys, double freq_Hz, const gnss::Geodetic& rx,
                                       const Eigen::Vector3d& rxEcef, const gnss::AzEl& azel,
                                       const gnss::GpsTime& t) const {
  const double model = iono_.delay(sys, freq_Hz, rx, azel, t).delay_m * atmo_.ionoScale;
  const double ratio = gnss::kFreqL1_Hz / freq_Hz;
  const double residual = atmo_.ionoGradient_mmPerKm * 1e-6 * gradientDistance_m(rxEcef) * ionoObliquity(azel.el_rad);
  return model + residual * ratio * ratio;
}

double ReceiverSimulator::troposphere_m(const gnss::Geodetic& rx, const Eigen::Vector3d& rxEcef, double el_rad) const {
  const double residual = atmo_.tropoGradient_mmPerKm * 1e-6 * gradientDistance_m(rxEcef) / std::sin(el_rad);
  return gnss::saastamoinenSlantDelay_m(rx, el_rad) + residual;
}

void ReceiverSimulator::advanceClock(double dt_s) {
  if (dt_s <= 0) return;
  clockOffset_s_ += clockDrift_sps_ * dt_s;
  if (s_.clock.randomWalk_sps > 0) clockDrift_sps_ += noiseRng_.normal(s_.clock.randomWalk_sps * std::sqrt(dt_s));
  if (s_.clock.millisecondJumps) {
    if (clockOffset_s_ > 0.5e-3) clockOffset_s_ -= 1e-3;
    if (clockOffset_s_ < -0.5e-3) clockOffset_s_ += 1e-3;
  }
}

void ReceiverSimulator::endArcs(gnss::SatId sat) {
  const std::size_t base = std::size_t(sat.denseIndex()) * slotsPerSat_;
  for (std::size_t k = 0; k < slotsPerSat_; ++k) arcs_[base + k].active = false;
  sats_[std::size_t(sat.denseIndex())].reflected = false;
}

void ReceiverSimulator::loseAllLocks() {
  for (Arc& a : arcs_) a.active = false;
  for (SatTrack& s : sats_) s.reflected = false;
  lastTracked_.clear();
}

void ReceiverSimulator::drawFaultEvents(const gnss::GpsTime& tag, double dt_s, FaultLog& log) {
  outliers_.clear();
  if (lastTracked_.empty() || dt_s <= 0) return;
  const FaultSettings& f = s_.faults;
  if (f.slipsPerHour > 0 && faultRng_.chance(f.slipsPerHour * dt_s / 3600.0)) {
    const gnss::SatId sat = lastTracked_[std::size_t(faultRng_.integer(0, int64_t(lastTracked_.size()) - 1))];
    const int64_t mag = faultRng_.integer(1, std::max(1, f.slipMaxCycles));
    const int64_t n = faultRng_.chance(0.5) ? mag : -mag;
    const bool lli = faultRng_.chance(f.slipLliFraction);
    const auto& codes = signals_.codes[std::size_t(sat.sys)];
    for (std::size_t k = 0; k < codes.size(); ++k) {
      Arc& a = arcs_[std::size_t(sat.denseIndex()) * slotsPerSat_ + k];
      if (!a.active) continue;
      const int64_t nk = f.slipSameCyclesAllBands || k == 0 ? n : n + faultRng_.integer(-3, 3);
      a.ambiguity_cyc += double(nk);
      a.newArc = a.newArc || lli;
      log.add(tag, s_.name.c_str(), sat.toString(), "L" + codes[k].toString(), "slip", double(nk), lli);
    }
  }
  if (f.outliersPerHour > 0 && faultRng_.chance(f.outliersPerHour * dt_s / 3600.0)) {
    PendingOutlier o;
    o.sat = lastTracked_[std::size_t(faultRng_.integer(0, int64_t(lastTracked_.size()) - 1))];
    o.signal = std::size_t(faultRng_.integer(0, int64_t(signals_.codes[std::size_t(o.sat.sys)].size()) - 1));
    o.offset_m = faultRng_.uniform(f.outlierMin_m, f.outlierMax_m) * (faultRng_.chance(0.5) ? 1 : -1);
    log.add(tag, s_.name.c_str(), o.sat.toString(), "C" + signals_.codes[std::size_t(o.sat.sys)][o.signal].toString(),
            "outlier", o.offset_m, false);
    outliers_.push_back(o);
  }
}

bool ReceiverSimulator::simulate(const gnss::GpsTime& tag, double dt_s, const Trajectory& traj,
                                 const EpochEnvironment& env, FaultLog& log, gnss::ObservationEpoch& out,
                                 TrajectoryState& truth) {
  advanceClock(dt_s);
  elapsed_s_ += std::max(0.0, dt_s);
  drawFaultEvents(tag, dt_s, log);
  const gnss::GpsTime tRx = tag - clockOffset_s_;
  truth = traj.at(tRx);
  const Eigen::Vector3d& rx = truth.pos_m;
  const gnss::Geodetic geo = gnss::ecefToGeodetic(rx);
  const bool inCanyon = env.canyon != nullptr;
  const NoiseSettings& n = s_.noise;
  const CanyonErrorSettings& cy = s_.canyon;
  const double lockLossRate = inCanyon ? cy.lockLossPerSatPerS : s_.faults.lockLossPerSatPerS;
  const double mpTau = inCanyon ? cy.multipathTau_s : n.multipathTau_s;

  out.clear();
  out.time = tag;
  counts_ = EpochCounts{};
  lastTracked_.clear();
  for (const gnss::SatId& sat : candidates_) {
    const std::size_t si = std::size_t(sat.denseIndex());
    // GLONASS draws from its own streams: adding R to a run leaves the other systems' noise as it was.
    const bool glonass = sat.sys == gnss::GnssSystem::GLONASS;
    RandomStream& noise = glonass ? glonassNoiseRng_ : noiseRng_;
    RandomStream& amb = glonass ? glonassAmbRng_ : ambRng_;
    const int channel = glonassChannel_[si];
    // Emission time: t_tx = t_rx - rho/c, rho with the Sagnac term (converges in 3 steps to < 1 ns).
    gnss::SatelliteState st;
    double rho = 0.075 * kSpeedOfLight_mps;
    bool ok = true;
    for (int it = 0; it < 3 && ok; ++it) {
      ok = eph_.satelliteState(sat, tRx - rho / kSpeedOfLight_mps, st);
      if (ok) rho = gnss::geometricRangeSagnac_m(st.pos_m, rx);
    }
    const gnss::GpsTime tTx = tRx - rho / kSpeedOfLight_mps;
    if (!ok || !st.healthy) { endArcs(sat); continue; }
    const gnss::AzEl azel = gnss::azimuthElevation(geo, rx, st.pos_m);
    if (azel.el_rad < s_.elevationMask_rad) { endArcs(sat); continue; }
    SignalPath path;
    if (inCanyon) path = env.canyon->path(azel.az_rad, azel.el_rad, truth.heading_rad, env.alongTrack_m, si);
    if (path.kind == LineOfSight::Blocked) { ++counts_.blocked; endArcs(sat); continue; }
    SatTrack& track = sats_[si];
    if (lockLossRate > 0 && noise.chance(lockLossRate * std::max(dt_s, 0.0))) {
      const double gap = noise.uniform(s_.faults.reacquireMin_s, s_.faults.reacquireMax_s);
      track.lostUntil_s = elapsed_s_ + gap;
      log.add(tag, s_.name.c_str(), sat.toString(), "*", "lock_loss", gap, true);
    }
    if (elapsed_s_ < track.lostUntil_s) { endArcs(sat); continue; }
    const bool reflected = path.kind == LineOfSight::Reflected;
    if (reflected != track.reflected) {
      // Switching between the direct and a reflected path is a deep fade: the receiver loses lock
      // and re-acquires on a new ambiguity (LLI), so the excess path never shows as a silent jump.
      const bool wasTracked = arcs_[si * slotsPerSat_].active;
      endArcs(sat);
      if (reflected) log.add(tag, s_.name.c_str(), sat.toString(), "*", "nlos_start", path.extraPath_m, false);
      else if (wasTracked) log.add(tag, s_.name.c_str(), sat.toString(), "*", "nlos_end", 0, true);
    }
    track.reflected = reflected;

    const Eigen::Vector3d los = (st.pos_m - rx).normalized();
    // d rho/dt, with the rate of the Sagnac term (omega/c)(x_s y_r - y_s x_r).
    const double we = gnss::earthRotationRate_radps(sat.sys) / kSpeedOfLight_mps;
    const double rangeRate = los.dot(st.vel_mps - truth.vel_mps) +
                             we * (st.vel_mps.x() * rx.y() + st.pos_m.x() * truth.vel_mps.y() -
                                   st.vel_mps.y() * rx.x() - st.pos_m.y() * truth.vel_mps.x());
    const double tropo = troposphere_m(geo, rx, azel.el_rad);
    const double f = elevationFactor(azel.el_rad);
    gnss::SatelliteObservation so;
    so.sat = sat;
    so.glonassChannel = int8_t(channel);
    so.glonassChannelKnown = glonass;
    so.firstSignal = uint16_t(out.signals.size());
    const auto& codes = signals_.codes[std::size_t(sat.sys)];
    for (std::size_t k = 0; k < codes.size(); ++k) {
      const double freq = gnss::carrierFrequency_Hz(sat.sys, codes[k].band, channel);
      if (freq <= 0) continue;
      const double lambda = kSpeedOfLight_mps / freq;
      Arc& arc = arcs_[si * slotsPerSat_ + k];
      if (!arc.active) {
        arc.active = true;
        arc.newArc = true;
        arc.ambiguity_cyc = double(amb.integer(-200000, 200000));
        arc.codeMp.reset(noise);
        arc.phaseMp.reset(noise);
        arc.haveLast = false;
      }
      const double iono = ionosphere_m(sat.sys, freq, geo, rx, azel, tRx);
      const double satClock = st.clockBias_s;
      const double gd = eph_.groupDelay_s(sat, codes[k].band, tTx);
      double codeWhite = n.codeZenith_m * f, phaseWhite = n.phaseZenith_m * f;
      double codeMp = n.codeMultipath_m * f, phaseMp = n.phaseMultipath_m * f;
      double dopplerSigma = n.dopplerZenith_Hz * f;
      if (inCanyon) {
        codeWhite = std::max(codeWhite, cy.codeNoise_m), phaseWhite = std::max(phaseWhite, cy.phaseNoise_m);
        codeMp = std::max(codeMp, cy.codeMultipath_m), phaseMp = std::max(phaseMp, cy.phaseMultipath_m);
        dopplerSigma *= cy.dopplerFactor;
      }
      const double mpC = codeMp * arc.codeMp.step(noise, std::max(dt_s, 0.0), mpTau);
      const double mpL = phaseMp * arc.phaseMp.step(noise, std::max(dt_s, 0.0), mpTau);
      const double clockTerm = kSpeedOfLight_mps * (clockOffset_s_ - satClock);
      gnss::SignalObservation sig;
      sig.code = codes[k];
      sig.pseudorange_m = rho + clockTerm - kSpeedOfLight_mps * gd + tropo + iono + mpC +
                          noise.normal(codeWhite) + path.extraPath_m;
      for (const PendingOutlier& o : outliers_)
        if (o.sat == sat && o.signal == k) sig.pseudorange_m += o.offset_m;
      sig.carrierPhase_cyc = (rho + clockTerm + tropo - iono + mpL + noise.normal(phaseWhite) + path.extraPath_m) /
                                 lambda + arc.ambiguity_cyc;
      // Atmosphere rate from the previous epoch (a backward difference: lags by dt/2).
      const double atmosphere = tropo - iono;
      const double atmosphereRate = arc.haveLast && dt_s > 0 ? (atmosphere - arc.lastAtmosphere_m) / dt_s : 0.0;
      arc.lastAtmosphere_m = atmosphere;
      arc.haveLast = true;
      sig.doppler_Hz = -(rangeRate + atmosphereRate + kSpeedOfLight_mps * (clockDrift_sps_ - st.clockDrift_sps)) / lambda +
                       noise.normal(dopplerSigma);
      double cn0 = n.cn0Horizon_dBHz + (n.cn0Zenith_dBHz - n.cn0Horizon_dBHz) * std::sin(azel.el_rad) -
                   (k > 0 ? 3.0 : 0.0) + noise.normal(1.0);
      if (inCanyon) cn0 -= cy.cn0Drop_dB;
      if (reflected) cn0 -= cy.nlosCn0Drop_dB;
      sig.cn0_dBHz = std::round(std::clamp(cn0, 20.0, 55.0) * 1000.0) / 1000.0;
      sig.ssi = uint8_t(std::clamp(int(sig.cn0_dBHz / 6.0), 1, 9));
      sig.lli = arc.newArc ? gnss::kLliSlip : 0;
      arc.newArc = false;
      out.signals.push_back(sig);
    }
    so.numSignals = uint16_t(out.signals.size() - so.firstSignal);
    if (so.numSignals == 0) continue;
    out.satellites.push_back(so);
    lastTracked_.push_back(sat);
    ++counts_.tracked;
    if (reflected) ++counts_.reflected;
    else ++counts_.clear;
    if (azel.el_rad >= 15.0 * gnss::kDegToRad) ++counts_.trackedAbove15;
  }
  return !out.satellites.empty();
}

}  // namespace gss::sim
