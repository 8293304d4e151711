#include "rtk_settings.h"

#include <functional>
#include <map>
#include <string>

#include "gss/gnss/constants.h"
#include "settings_table.h"

namespace gss::app {

namespace {

using Opt = rtk::RtkOptions;
using Table = SettingsTable<Opt>;
constexpr auto number = Table::number;
constexpr auto flag = Table::flag;

const Table::Table& setters() {
  constexpr double d2r = gnss::kDegToRad;
  static const Table::Table s = {
      {"systems",
       [](Opt& o, const std::string& v, std::string& problem) {
         gnss::SystemMask m = 0;
         if (!gnss::parseSystemMask(v, m) || m == 0) problem = "expected letters of G,R,E,C,J";
         else o.systems = m;
       }},
      {"exclude",
       [](Opt& o, const std::string& v, std::string& problem) {
         std::string bad;
         if (!o.excludedSatellites.parse(v, &bad)) problem = "expected satellite ids like G01 R05, not '" + bad + "'";
       }},
      {"freqs", number(1, 3, [](Opt& o, double d) { o.numFrequencies = int(d); })},
      {"elmask", number(0, 89.9, [=](Opt& o, double d) { o.elevationMask_rad = d * d2r; })},
      {"err_a", number(0, 1, [](Opt& o, double d) { o.phaseErrorA_m = d; })},
      {"err_b", number(0, 1, [](Opt& o, double d) { o.phaseErrorB_m = d; })},
      {"eratio", number(1, 10000, [](Opt& o, double d) { o.codePhaseRatio = d; })},
      {"eratio_converged", number(0, 1e6, [](Opt& o, double d) { o.codePhaseRatioConverged = d; })},
      {"eratio_without_doppler", number(0, 1e6, [](Opt& o, double d) { o.codePhaseRatioWithoutDoppler = d; })},
      {"eratio_init_epochs", number(0, 1e9, [](Opt& o, double d) { o.codeRatioInitEpochs = int(d); })},
      {"err_snr", number(0, 10, [](Opt& o, double d) { o.snrErrorFactor_m = d; })},
      {"snr_max", number(0, 100, [](Opt& o, double d) { o.snrMax_dBHz = d; })},
      {"cn0_deficit_weight", number(0, 10, [](Opt& o, double d) { o.cn0DeficitWeight = d; })},
      {"cn0_deficit_free", number(0, 60, [](Opt& o, double d) { o.cn0DeficitFree_dB = d; })},
      {"cn0_elevation_slope", number(0, 40, [](Opt& o, double d) { o.cn0ElevationSlope_dB = d; })},
      {"glonass_err_factor", number(0.1, 100, [](Opt& o, double d) { o.glonassErrorFactor = d; })},
      {"iono", flag([](Opt& o, bool b) { o.useIonosphere = b; })},
      {"trop", flag([](Opt& o, bool b) { o.useTroposphere = b; })},
      {"trop_humidity", number(0, 1, [](Opt& o, double d) { o.troposphereHumidity = d; })},
      {"max_age", number(0, 3600, [](Opt& o, double d) { o.maxBaseAge_s = d; })},
      {"gate_phase", number(0, 1e6, [](Opt& o, double d) { o.maxInnovationPhase_m = d; })},
      {"gate_code", number(0, 1e6, [](Opt& o, double d) { o.maxInnovationCode_m = d; })},
      {"gate_code_sigmas", number(0, 1000, [](Opt& o, double d) { o.codeGatePositionSigmas = d; })},
      {"gate_phase_sigmas", number(0, 1000, [](Opt& o, double d) { o.phaseGateSigmas = d; })},
      {"postfit_sigma", number(0, 1000, [](Opt& o, double d) { o.postfitSigmaFactor = d; })},
      {"max_postfit_resets", number(0, 100, [](Opt& o, double d) { o.maxPostfitResets = int(d); })},
      {"innovation_test_alpha", number(0, 0.5, [](Opt& o, double d) { o.innovationTestAlpha = d; })},
      {"reset_when_lost", flag([](Opt& o, bool b) { o.resetWhenLost = b; })},
      {"reset_pos_sigma", number(0, 1e6, [](Opt& o, double d) { o.resetPositionSigma_m = d; })},
      {"reset_pos_with_doppler", flag([](Opt& o, bool b) { o.resetPositionWithoutDopplerOnly = !b; })},
      {"adaptive_weights", flag([](Opt& o, bool b) { o.adaptiveWeights = b; })},
      {"adaptive_max_factor", number(1, 1e6, [](Opt& o, double d) { o.adaptiveMaxFactor = d; })},
      {"code_robust_k", number(0, 1000, [](Opt& o, double d) { o.codeRobustK = d; })},
      {"doppler_sigma", number(0, 100, [](Opt& o, double d) { o.dopplerSigma_mps = d; })},
      {"bias_init", [](Opt& o, const std::string& v, std::string& problem) {
         if (v == "predicted") o.biasInitFromPrediction = true;
         else if (v == "code") o.biasInitFromPrediction = false;
         else problem = "expected predicted or code";
       }},
      {"model",
       [](Opt& o, const std::string& v, std::string& problem) {
         if (v == "kinematic") o.positionModel = rtk::PositionModel::Kinematic;
         else if (v == "static") o.positionModel = rtk::PositionModel::Static;
         else problem = "expected kinematic or static";
       }},
      {"dynamics", flag([](Opt& o, bool b) { o.dynamics = b; })},
      {"velocity_tau_without_doppler", number(0, 1e6, [](Opt& o, double d) { o.velocityTimeConstantWithoutDoppler_s = d; })},
      {"accel_h", number(0, 100, [](Opt& o, double d) { o.accelNoiseH_mps2 = d; })},
      {"accel_v", number(0, 100, [](Opt& o, double d) { o.accelNoiseV_mps2 = d; })},
      {"bias_noise", number(0, 10, [](Opt& o, double d) { o.biasNoise_cyc = d; })},
      {"init_bias_std", number(0.1, 1e4, [](Opt& o, double d) { o.initialBiasStd_cyc = d; })},
      {"max_outage", number(0, 1e6, [](Opt& o, double d) { o.maxOutage_epochs = int(d); })},
      {"slip_gf", number(0, 100, [](Opt& o, double d) { o.slipGeometryFree_m = d; })},
      {"slip_mw", number(0, 1000, [](Opt& o, double d) { o.slipMelbourneWubbena_cyc = d; })},
      {"slip_doppler", number(0, 1e6, [](Opt& o, double d) { o.slipDoppler_cyc = d; })},
      {"slip_gf_window", number(0, 1000, [](Opt& o, double d) { o.slipGfWindow_epochs = int(d); })},
      {"slip_gf_window_step", number(0, 100, [](Opt& o, double d) { o.slipGfWindowStep_m = d; })},
      {"armode",
       [](Opt& o, const std::string& v, std::string& problem) {
         if (!rtk::parseArMode(v.c_str(), o.arMode)) problem = "expected off, continuous, instantaneous or fix-and-hold";
       }},
      {"ratio", number(1, 1000, [](Opt& o, double d) { o.ratioThreshold = d; })},
      {"min_success_rate", number(0, 1, [](Opt& o, double d) { o.minSuccessRate = d; })},
      {"ratio_override", number(1, 1e9, [](Opt& o, double d) { o.ratioOverridingSuccessRate = d; })},
      {"ar_chi2_z", number(0, 100, [](Opt& o, double d) { o.arChiSquareZ = d; })},
      {"ar_max_shift_chi2", number(0, 1e9, [](Opt& o, double d) { o.arMaxShiftChi2 = d; })},
      {"ar_fixed_residual_k", number(0, 1e3, [](Opt& o, double d) { o.arFixedResidualSigmaFactor = d; })},
      {"min_lock", number(0, 1e6, [](Opt& o, double d) { o.minLockForAr = int(d); })},
      {"ar_elmask", number(0, 89.9, [=](Opt& o, double d) { o.arElevationMask_rad = d * d2r; })},
      {"glonass_ar", flag([](Opt& o, bool b) { o.glonassAr = b; })},
      {"partial_ar", flag([](Opt& o, bool b) { o.partialAr = b; })},
      {"max_partial_exclusions", number(0, 100, [](Opt& o, double d) { o.maxPartialExclusions = int(d); })},
      {"min_ambiguities", number(1, 100, [](Opt& o, double d) { o.minAmbiguities = int(d); })},
      {"ar_min_dd_sats", number(0, 100, [](Opt& o, double d) { o.arMinDdSatellites = int(d); })},
      {"ar_small_set_lock", number(0, 1e6, [](Opt& o, double d) { o.arSmallSetMinLock_s = d; })},
      {"ar_max_pos_var", number(0, 1e9, [](Opt& o, double d) { o.arMaxPosVariance_m2 = d; })},
      {"min_fix_hold", number(0, 1e6, [](Opt& o, double d) { o.minFixForHold = int(d); })},
      {"hold_partial", flag([](Opt& o, bool b) { o.holdPartialFixes = b; })},
      {"fbkf_fix_float_chi2", number(0, 1e9, [](Opt& o, double d) { o.fbkfFixFloatChi2 = d; })},
      {"fbkf_float_float_chi2", number(0, 1e9, [](Opt& o, double d) { o.fbkfFloatFloatChi2 = d; })},
      {"fbkf_combine_velocity", flag([](Opt& o, bool b) { o.fbkfCombineVelocity = b; })},
      {"hold_var", number(1e-9, 1, [](Opt& o, double d) { o.holdVariance_cyc2 = d; })},
  };
  return s;
}

}  // namespace

rtk::RtkOptions rtkOptionsFromConfig(IniConfig& cfg) {
  rtk::RtkOptions o;
  Table::read(cfg, "rtk", setters(), o, "config/default.ini");
  return o;
}

const char* rtkSettingsHelp() {
  return "  [rtk] keys (INI file or --set rtk.KEY=VALUE; each is documented in config/default.ini):\n"
         "    systems exclude freqs elmask err_a err_b eratio eratio_converged eratio_without_doppler eratio_init_epochs err_snr snr_max cn0_deficit_weight cn0_deficit_free cn0_elevation_slope glonass_err_factor iono trop trop_humidity max_age\n"
         "    gate_phase gate_code gate_code_sigmas gate_phase_sigmas reset_when_lost reset_pos_sigma reset_pos_with_doppler postfit_sigma max_postfit_resets innovation_test_alpha adaptive_weights adaptive_max_factor code_robust_k doppler_sigma bias_init model dynamics velocity_tau_without_doppler accel_h accel_v bias_noise init_bias_std max_outage\n"
         "    slip_gf slip_mw slip_doppler slip_gf_window slip_gf_window_step armode ratio min_success_rate ratio_override ar_chi2_z ar_max_shift_chi2 ar_fixed_residual_k min_lock ar_elmask glonass_ar partial_ar\n"
         "    max_partial_exclusions min_ambiguities ar_min_dd_sats ar_small_set_lock ar_max_pos_var min_fix_hold hold_partial hold_var\n"
         "    fbkf_fix_float_chi2 fbkf_float_float_chi2 fbkf_combine_velocity\n";
}

}  // namespace gss::app
