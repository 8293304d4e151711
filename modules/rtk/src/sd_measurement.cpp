#include "gss/rtk/sd_measurement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gss/gnss/constants.h"

namespace gss::rtk {

double roverModel_m(const SatelliteRecord& s, double range_m) {
  return range_m - gnss::kSpeedOfLight_mps * s.satClock_s + s.tropo_m;
}

double slotIonosphere_m(const SatelliteRecord& s, int f) {
  return s.ionoL1_m * (gnss::kFreqL1_Hz / s.freq_Hz(f)) * (gnss::kFreqL1_Hz / s.freq_Hz(f));
}

SdResidual sdResidual(const SatelliteRecord& s, int f, double model_m) {
  const SlotObservation& o = s.slot[f];
  const double iono = slotIonosphere_m(s, f);
  SdResidual r;
  r.phase_m = s.wavelength_m(f) * o.roverPhase_cyc - model_m + iono - o.basePhaseResidual_m;
  r.code_m = o.roverCode_m - model_m - iono - o.baseCodeResidual_m;
  return r;
}

double sdInitialBias_cyc(const SatelliteRecord& s, int f) {
  const SlotObservation& o = s.slot[f];
  const double lambda = s.wavelength_m(f);
  const double iono = slotIonosphere_m(s, f);
  return (lambda * o.roverPhase_cyc - o.roverCode_m + 2.0 * iono - o.basePhaseResidual_m + o.baseCodeResidual_m) / lambda;
}

double roverRangeRate_mps(const SatelliteRecord& s, const Eigen::Vector3d& rx, const Eigen::Vector3d& los) {
  // -lambda D = e.(v_s - v_r) + c (dtr_dot - dts_dot) + Sagnac rate.
  const Eigen::Vector3d& vs = s.satVel_mps;
  const double sagnacRate = gnss::kOmegaEarthGps_radps / gnss::kSpeedOfLight_mps * (vs.x() * rx.y() - vs.y() * rx.x());
  return -s.wavelength_m(0) * double(s.slot[0].roverDoppler_Hz) - los.dot(vs) +
         gnss::kSpeedOfLight_mps * s.satClockDrift_sps - sagnacRate;
}

double sdPhaseVariance_m2(const RtkOptions& opt, const SatelliteRecord& rec) {
  const double fact = rec.sat.sys == gnss::GnssSystem::GLONASS ? opt.glonassErrorFactor : 1.0;
  const double s = std::max(std::sin(double(rec.el_rad)), 0.05);
  // Single difference of two receivers: twice the zero-difference variance.
  double var = 2.0 * (opt.phaseErrorA_m * opt.phaseErrorA_m + opt.phaseErrorB_m * opt.phaseErrorB_m / (s * s));
  if (opt.snrErrorFactor_m > 0 && rec.roverCn0_dBHz > 0 && rec.roverCn0_dBHz < opt.snrMax_dBHz)
    var += opt.snrErrorFactor_m * opt.snrErrorFactor_m * std::pow(10.0, 0.1 * (opt.snrMax_dBHz - rec.roverCn0_dBHz));
  return fact * fact * var * cn0DeficitVarianceFactor(opt, rec);
}

void assignCn0Deficits(SatelliteRecord* first, SatelliteRecord* last, double elevationSlope_dB) {
  const auto zenithCn0 = [&](const SatelliteRecord& r) {
    return double(r.roverCn0_dBHz) + elevationSlope_dB * (1.0 - std::sin(double(r.el_rad)));
  };
  double strongest = -std::numeric_limits<double>::infinity();
  for (const SatelliteRecord* r = first; r != last; ++r)
    if (r->roverCn0_dBHz > 0) strongest = std::max(strongest, zenithCn0(*r));
  for (SatelliteRecord* r = first; r != last; ++r)
    r->roverCn0Deficit_dB = r->roverCn0_dBHz > 0 ? uint8_t(std::clamp(std::lround(strongest - zenithCn0(*r)), 0L, 255L)) : 0;
}

double cn0DeficitVarianceFactor(const RtkOptions& opt, const SatelliteRecord& rec) {
  const double excess_dB = double(rec.roverCn0Deficit_dB) - opt.cn0DeficitFree_dB;
  if (opt.cn0DeficitWeight <= 0 || excess_dB <= 0) return 1.0;
  return std::pow(10.0, 0.1 * opt.cn0DeficitWeight * excess_dB);
}

}  // namespace gss::rtk
