#include "gss/sim/degrader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/rinex_obs.h"
#include "gss/gnss/rinex_obs_writer.h"
#include "gss/gnss/signal.h"
#include "count_histogram.h"

namespace gss::sim {

DegraderSettings degraderSettingsFromConfig(const ScenarioConfig& cfg) {
  DegraderSettings s;
  s.canyon = canyonFromConfig(cfg);
  s.errors = canyonErrorsFromConfig(cfg);
  s.faults = faultsFromConfig(cfg);
  s.outages = outagesFromConfig(cfg);
  s.maxSatsInCanyon = cfg.integer("canyon.max_sats", 0, 0, 200);
  s.seed = uint64_t(cfg.number("scenario.seed", 1, 0, 9.0e15));
  return s;
}

Degrader::Degrader(const gnss::EphemerisStore& eph, const Trajectory& truth, const DegraderSettings& s)
    : eph_(eph), truth_(truth), s_(s), noiseRng_(s.seed, 101), faultRng_(s.seed, 102), ambRng_(s.seed, 103) {}

Degrader::SignalState& Degrader::signalState(gnss::SatId sat, gnss::SignalCode code) {
  const uint32_t key = (uint32_t(sat.denseIndex()) << 16) | (uint32_t(uint8_t(code.band)) << 8) | uint8_t(code.attribute);
  auto it = signals_.find(key);
  if (it == signals_.end()) {
    it = signals_.emplace(key, SignalState{}).first;
    it->second.codeMp.reset(noiseRng_);
    it->second.phaseMp.reset(noiseRng_);
  }
  return it->second;
}

void Degrader::restartArcs(gnss::SatId sat) {
  const uint32_t lo = uint32_t(sat.denseIndex()) << 16, hi = lo + 0xFFFF;
  for (auto it = signals_.lower_bound(lo); it != signals_.end() && it->first <= hi; ++it) {
    it->second.phaseOffset_cyc += double(ambRng_.integer(-5000, 5000));
    it->second.lliPending = true;
  }
}

DegraderStats Degrader::run(const std::string& inObs, const std::string& outObs, FaultLog& log) {
  gnss::RinexObsReader reader(inObs);
  gnss::RinexObsHeader header = reader.header();
  header.comments.push_back("Degraded by gssrtk simulate --degrade (seed " + std::to_string(s_.seed) + "):");
  header.comments.push_back("canyon masking/NLOS/multipath, slips, outliers, outages.");
  header.comments.push_back("Injected faults are listed in faults.csv (evaluation only).");
  gnss::RinexObsWriter writer(outObs, header);
  CanyonSchedule schedule(s_.canyon, s_.seed);
  std::unique_ptr<StreetCanyon> canyon;
  uint64_t canyonId = ~uint64_t(0);
  CountHistogram satsIn, satsOut, satsOutCanyon;
  DegraderStats st;
  gnss::ObservationEpoch in, out;
  gnss::GpsTime first, prev;
  bool haveFirst = false;
  double along_m = 0, outageEnd_s = -1;
  Eigen::Vector3d lastPos = Eigen::Vector3d::Zero();
  struct Candidate {
    std::size_t index;
    double el_rad;
    SignalPath path;
  };
  std::vector<Candidate> cands;
  while (reader.next(in)) {
    if (in.flag == gnss::EpochFlag::CycleSlipRecords) continue;
    ++st.epochsIn;
    satsIn.add(int(in.satellites.size()));
    if (!haveFirst) first = prev = in.time, haveFirst = true;
    const double t_s = in.time - first, dt = std::max(0.0, in.time - prev);
    prev = in.time;
    if (!truth_.covers(in.time)) {  // outside the truth: passed through unchanged
      ++st.epochsWithoutTruth;
      writer.write(in);
      ++st.epochsOut;
      continue;
    }
    const bool inCanyon = schedule.inCanyon(t_s);
    if (inCanyon && schedule.windowId() != canyonId) {
      canyonId = schedule.windowId();
      canyon = std::make_unique<StreetCanyon>(s_.canyon, s_.seed, canyonId);
      along_m = 0;
      log.add(in.time, "rover", "*", "*", "canyon_start", double(canyonId), false);
    } else if (!inCanyon && canyon) {
      canyon.reset();
      canyonId = ~uint64_t(0);
      log.add(in.time, "rover", "*", "*", "canyon_end", 0, false);
    }
    const TrajectoryState rs = truth_.at(in.time);
    if (st.epochsOut > 0) along_m += (rs.pos_m - lastPos).norm();
    lastPos = rs.pos_m;
    // Outages: the epoch is dropped; every arc restarts afterwards.
    if (t_s < outageEnd_s) continue;
    if (outageEnd_s >= 0) {
      outageEnd_s = -1;
      for (auto& [idx, sat] : sats_) sat.wasTracked = false;
      for (auto& [key, sig] : signals_) sig.phaseOffset_cyc += double(ambRng_.integer(-5000, 5000)), sig.lliPending = true;
      log.add(in.time, "rover", "*", "*", "outage_end", 0, false);
    }
    if (s_.outages.perHour > 0 && dt > 0 && faultRng_.chance(s_.outages.perHour * dt / 3600.0)) {
      const double len = std::max(1.0, faultRng_.exponential(s_.outages.mean_s));
      outageEnd_s = t_s + len;
      ++st.outages;
      log.add(in.time, "rover", "*", "*", "outage_start", len, false);
      continue;
    }
    // Satellite directions and the canyon's verdict.
    const gnss::Geodetic geo = gnss::ecefToGeodetic(rs.pos_m);
    cands.clear();
    for (std::size_t i = 0; i < in.satellites.size(); ++i) {
      const gnss::SatelliteObservation& so = in.satellites[i];
      double p = 0.075 * gnss::kSpeedOfLight_mps;
      for (auto* s = in.begin(so); s != in.end(so); ++s)
        if (gnss::hasValue(s->pseudorange_m)) { p = s->pseudorange_m; break; }
      gnss::SignalGeometry g;
      double el = gnss::kPi / 2, az = 0;
      if (computeSignalGeometry(eph_, so.sat, in.time, p, g)) {
        const gnss::AzEl ae = gnss::azimuthElevation(geo, rs.pos_m, g.sat.pos_m);
        el = ae.el_rad, az = ae.az_rad;
      }
      SignalPath path;
      if (canyon && el > 0) path = canyon->path(az, el, rs.heading_rad, along_m, uint64_t(so.sat.denseIndex()));
      cands.push_back({i, el, path});
    }
    if (canyon && s_.maxSatsInCanyon > 0) {  // keep the highest satellites beyond the cap
      std::vector<Candidate*> vis;
      for (Candidate& c : cands)
        if (c.path.kind != LineOfSight::Blocked) vis.push_back(&c);
      std::sort(vis.begin(), vis.end(), [](const Candidate* a, const Candidate* b) { return a->el_rad > b->el_rad; });
      for (std::size_t k = std::size_t(s_.maxSatsInCanyon); k < vis.size(); ++k) vis[k]->path.kind = LineOfSight::Blocked;
    }
    // Random fault events of this epoch pick a satellite of the epoch.
    int slipSat = -1, outlierSat = -1;
    if (s_.faults.slipsPerHour > 0 && faultRng_.chance(s_.faults.slipsPerHour * dt / 3600.0) && !cands.empty())
      slipSat = int(faultRng_.integer(0, int64_t(cands.size()) - 1));
    if (s_.faults.outliersPerHour > 0 && faultRng_.chance(s_.faults.outliersPerHour * dt / 3600.0) && !cands.empty())
      outlierSat = int(faultRng_.integer(0, int64_t(cands.size()) - 1));
    const int64_t slipMag = faultRng_.integer(1, std::max(1, s_.faults.slipMaxCycles));
    const int64_t slipN = faultRng_.chance(0.5) ? slipMag : -slipMag;
    const bool slipLli = faultRng_.chance(s_.faults.slipLliFraction);
    const double outlierM = faultRng_.uniform(s_.faults.outlierMin_m, s_.faults.outlierMax_m) * (faultRng_.chance(0.5) ? 1 : -1);

    out.clear();
    out.time = in.time;
    out.flag = in.flag;
    out.receiverClockOffset_s = in.receiverClockOffset_s;
    const double lockRate = canyon ? s_.errors.lockLossPerSatPerS : s_.faults.lockLossPerSatPerS;
    for (std::size_t ci = 0; ci < cands.size(); ++ci) {
      const Candidate& c = cands[ci];
      const gnss::SatelliteObservation& so = in.satellites[c.index];
      SatState& ss = sats_[so.sat.denseIndex()];
      if (c.path.kind == LineOfSight::Blocked) { ss.wasTracked = false; continue; }
      if (lockRate > 0 && noiseRng_.chance(lockRate * dt)) {
        const double gap = noiseRng_.uniform(s_.faults.reacquireMin_s, s_.faults.reacquireMax_s);
        ss.lostUntil_s = t_s + gap;
        ++st.lockLosses;
        log.add(in.time, "rover", so.sat.toString(), "*", "lock_loss", gap, true);
      }
      if (t_s < ss.lostUntil_s) { ss.wasTracked = false; continue; }
      const bool reflected = c.path.kind == LineOfSight::Reflected;
      // Re-acquired, or switched between direct and reflected path (a deep fade): new ambiguity.
      if (!ss.wasTracked || reflected != ss.wasReflected) restartArcs(so.sat);
      ss.wasTracked = true;
      if (reflected && !ss.wasReflected) log.add(in.time, "rover", so.sat.toString(), "*", "nlos_start", c.path.extraPath_m, false);
      ss.wasReflected = reflected;
      gnss::SatelliteObservation o = so;
      o.firstSignal = uint16_t(out.signals.size());
      // GLONASS FDMA wavelength: the header's channel, else the nav file's (RINEX 2 has no header one).
      int channel = so.glonassChannel;
      if (so.sat.sys == gnss::GnssSystem::GLONASS && !so.glonassChannelKnown) channel = eph_.glonassChannel(so.sat).value_or(0);
      std::size_t k = 0;
      for (auto* sig = in.begin(so); sig != in.end(so); ++sig, ++k) {
        gnss::SignalObservation s = *sig;
        SignalState& state = signalState(so.sat, s.code);
        const double lambda = gnss::carrierWavelength_m(so.sat.sys, s.code.band, channel);
        double codeErr = c.path.extraPath_m, phaseErr_m = c.path.extraPath_m;
        if (canyon) {
          codeErr += s_.errors.codeMultipath_m * state.codeMp.step(noiseRng_, dt, s_.errors.multipathTau_s) +
                     noiseRng_.normal(s_.errors.codeNoise_m);
          phaseErr_m += s_.errors.phaseMultipath_m * state.phaseMp.step(noiseRng_, dt, s_.errors.multipathTau_s) +
                        noiseRng_.normal(s_.errors.phaseNoise_m);
          if (gnss::hasValue(s.cn0_dBHz)) s.cn0_dBHz -= s_.errors.cn0Drop_dB + (reflected ? s_.errors.nlosCn0Drop_dB : 0.0);
        }
        if (int(ci) == slipSat && gnss::hasValue(s.carrierPhase_cyc)) {
          const int64_t nk = s_.faults.slipSameCyclesAllBands || k == 0 ? slipN : slipN + faultRng_.integer(-3, 3);
          state.phaseOffset_cyc += double(nk);
          state.lliPending = state.lliPending || slipLli;
          ++st.slips;
          log.add(in.time, "rover", so.sat.toString(), "L" + s.code.toString(), "slip", double(nk), slipLli);
        }
        if (int(ci) == outlierSat && k == 0 && gnss::hasValue(s.pseudorange_m)) {
          codeErr += outlierM;
          ++st.outliers;
          log.add(in.time, "rover", so.sat.toString(), "C" + s.code.toString(), "outlier", outlierM, false);
        }
        if (gnss::hasValue(s.pseudorange_m)) s.pseudorange_m += codeErr;
        if (gnss::hasValue(s.carrierPhase_cyc) && lambda > 0) {
          s.carrierPhase_cyc += phaseErr_m / lambda + state.phaseOffset_cyc;
          if (state.lliPending) s.lli |= gnss::kLliSlip, state.lliPending = false;
        }
        out.signals.push_back(s);
      }
      o.numSignals = uint16_t(out.signals.size() - o.firstSignal);
      out.satellites.push_back(o);
    }
    if (canyon) ++st.canyonEpochs, satsOutCanyon.add(int(out.satellites.size()));
    satsOut.add(int(out.satellites.size()));
    if (out.satellites.empty()) continue;
    writer.write(out);
    ++st.epochsOut;
  }
  writer.close();
  st.medianSatsIn = satsIn.median();
  st.medianSatsOut = satsOut.median();
  st.medianSatsOutCanyon = satsOutCanyon.median();
  return st;
}

}  // namespace gss::sim
