#pragma once
/** @file sd_measurement.h
 *  The single-difference (rover - base) measurement formation shared by the RTK filter and the
 *  graph builder, so both see exactly the same numbers. The store keeps the base's zero-difference
 *  residuals (its model already removed), so the SD residual at a trial rover position x is
 *    phase_m = lambda Phi_r - m_r(x) + I - basePhaseResidual,   m_r(x) = rho(s, x) - c dts + T_r
 *    code_m  = P_r          - m_r(x) - I - baseCodeResidual,
 *  without the SD bias term lambda B. The graph evaluates it at x = base (so that phase_m + rho(s,b)
 *  - rho(s,x) is the filter's residual at x; each SD term minus rho(s,b) is formed in double before
 *  any differencing). The SD variance model is the filter's elevation model (rover + base). */
#include <Eigen/Core>

#include "gss/gnss/satellite.h"
#include "gss/rtk/measurement_store.h"
#include "gss/rtk/rtk_options.h"

namespace gss::rtk {

/** Rover zero-difference model without the ionosphere: m_r = range - c dts + T_r [m]. */
double roverModel_m(const SatelliteRecord& s, double range_m);

/** Broadcast ionosphere on slot `f`: I_L1 (f_L1 / f)^2 [m] (0 when the store has none). */
double slotIonosphere_m(const SatelliteRecord& s, int f);

struct SdResidual {
  double phase_m = 0;  ///< lambda Phi_r - model + I - basePhaseResidual
  double code_m = 0;   ///< P_r - model - I - baseCodeResidual
};
/** SD residuals of slot `f` (which must have phase and code) for a rover model value `model_m`. */
SdResidual sdResidual(const SatelliteRecord& s, int f, double model_m);

/** Initial SD bias of a new arc: B ~ (lambda Phi_sd - P_sd) / lambda; the geometry cancels, the
 *  ionosphere counts twice [cycles]. */
double sdInitialBias_cyc(const SatelliteRecord& s, int f);

/** Rover Doppler of slot 0 as a range rate free of the satellite's motion and clock drift:
 *  -lambda D - e.v_s + c dts_dot - Sagnac rate = -e.v_r + c dtr_dot [m/s] (RINEX: D > 0 when the
 *  range shrinks); `los` = unit vector rover -> satellite, `rx_m` the rover position. */
double roverRangeRate_mps(const SatelliteRecord& s, const Eigen::Vector3d& rx_m, const Eigen::Vector3d& los);

/** Variance of an SD phase: 2 fact^2 (a^2 + b^2 / sin^2 el) (two receivers; fact = GLONASS factor;
 *  sin el floored at 0.05), plus the rover's C/N0 term fact^2 c^2 10^((snrMax - C/N0) / 10) when
 *  RtkOptions::snrErrorFactor_m > 0 and the record has a C/N0 below snrMax, times the relative C/N0
 *  factor cn0DeficitVarianceFactor [m^2]. Code variances are eratio^2 times this one. */
double sdPhaseVariance_m2(const RtkOptions& opt, const SatelliteRecord& s);

/** Relative C/N0 of one epoch's records: each C/N0 referred to the zenith, z = C/N0 + slope (1 - sin
 *  el) (the antenna gain's fall towards the horizon, RtkOptions::cn0ElevationSlope_dB), and the
 *  deficit max_j z_j - z_i stored in roverCn0Deficit_dB. A reflected (NLOS) signal arrives weaker
 *  than the direct ones of its epoch; a canyon that attenuates every satellite alike moves nothing. */
void assignCn0Deficits(SatelliteRecord* first, SatelliteRecord* last, double elevationSlope_dB);

/** Variance factor of the relative C/N0 model: 10^(w max(0, d - d_free) / 10) for the record's
 *  deficit d (RtkOptions::cn0DeficitWeight w, cn0DeficitFree_dB d_free); 1 when w = 0. */
double cn0DeficitVarianceFactor(const RtkOptions& opt, const SatelliteRecord& s);

}  // namespace gss::rtk
