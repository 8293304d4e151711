#include "gss_settings.h"

#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>

#include "settings_table.h"

namespace gss::app {

namespace {

using Opt = graph::GssmOptions;
using Table = SettingsTable<Opt>;
constexpr auto number = Table::number;
constexpr auto wholeNumber = Table::wholeNumber;
constexpr auto flag = Table::flag;

/** The setter of an off / gps-qzss / all key into `field`. */
auto interSystemPairs(graph::InterSystemPairs Opt::*field) {
  return [field](Opt& o, const std::string& v, std::string& problem) {
    if (v == "off") o.*field = graph::InterSystemPairs::Off;
    else if (v == "gps-qzss") o.*field = graph::InterSystemPairs::GpsQzss;
    else if (v == "all") o.*field = graph::InterSystemPairs::All;
    else problem = "expected off, gps-qzss or all";
  };
}

const Table::Table& setters() {
  static const Table::Table s = {
      {"code_ratio", number(1, 1e6, [](Opt& o, double d) { o.codePhaseRatio = d; })},
      {"code_ratio_without_doppler", number(1, 1e6, [](Opt& o, double d) { o.codePhaseRatioWithoutDoppler = d; })},
      {"code_ratio_redundant", number(1, 1e6, [](Opt& o, double d) { o.codePhaseRatioRedundant = d; })},
      {"code_redundant_min_sats", number(0, 200, [](Opt& o, double d) { o.codeRedundantMinSatellites = int(d); })},
      {"code_huber_k", number(0, 1e3, [](Opt& o, double d) { o.codeHuberK = d; })},
      {"phase_huber_k", number(0, 1e3, [](Opt& o, double d) { o.phaseHuberK = d; })},
      {"filter_rejections", flag([](Opt& o, bool b) { o.useFilterRejections = b; })},
      {"filter_innovation_test", flag([](Opt& o, bool b) { o.filterInnovationTest = b; })},
      {"filter_rejection_max_fraction", number(0, 1, [](Opt& o, double d) { o.filterRejectionMaxFraction = d; })},
      {"readmit_sigma", number(0, 1e6, [](Opt& o, double d) { o.readmitSigmaFactor = d; })},
      {"jerk_h", number(0, 1e4, [](Opt& o, double d) { o.jerkSqrtPsdH = d; })},
      {"jerk_v", number(0, 1e4, [](Opt& o, double d) { o.jerkSqrtPsdV = d; })},
      {"max_doppler_interval", number(0, 1e6, [](Opt& o, double d) { o.maxDopplerInterval_s = d; })},
      {"doppler_sigma", number(0, 100, [](Opt& o, double d) { o.dopplerSigma_mps = d; })},
      {"doppler_curvature", flag([](Opt& o, bool b) { o.dopplerCurvature = b; })},
      {"inter_system_phase", interSystemPairs(&Opt::interSystemPhase)},
      {"inter_system_code", interSystemPairs(&Opt::interSystemCode)},
      {"inter_system_without_dds", interSystemPairs(&Opt::interSystemWithoutDds)},
      {"doppler_huber_k", number(0, 1e3, [](Opt& o, double d) { o.dopplerHuberK = d; })},
      {"max_motion_gap", number(0, 1e6, [](Opt& o, double d) { o.maxMotionGap_s = d; })},
      {"prior_sigma", number(0, 1e7, [](Opt& o, double d) { o.positionPriorSigma_m = d; })},
      {"cn0_deficit_weight", number(0, 10, [](Opt& o, double d) { o.cn0DeficitWeight = d; })},
      {"moving_gap_min", number(0, 1e6, [](Opt& o, double d) { o.movingGapMin_s = d; })},
      {"stationary_speed", number(0, 1e3, [](Opt& o, double d) { o.stationarySpeed_mps = d; })},
      {"no_reverse_sigma", number(0, 1e6, [](Opt& o, double d) { o.noReverseSigma_m = d; })},
      {"no_reverse_reach", number(1, 1e6, [](Opt& o, double d) { o.noReverseReach = int(d); })},
      {"no_reverse_min_code_dds", number(1, 1000, [](Opt& o, double d) { o.noReverseMinCodeDds = int(d); })},
      {"moving_gap_prior_sigma", number(1e-3, 1e7, [](Opt& o, double d) { o.movingGapPriorSigma_m = d; })},
      {"max_iterations", number(1, 1000, [](Opt& o, double d) { o.maxIterations = int(d); })},
      {"ordering",
       [](Opt& o, const std::string& v, std::string& problem) {
         if (v == "nesdis") o.ordering = graph::Ordering::Nesdis;
         else if (v == "metis") o.ordering = graph::Ordering::Metis;
         else if (v == "amd") o.ordering = graph::Ordering::Amd;
         else if (v == "default") o.ordering = graph::Ordering::CholmodDefault;
         else problem = "expected nesdis, metis, amd or default";
       }},
      {"reweight_passes", number(0, 10, [](Opt& o, double d) { o.reweightPasses = int(d); })},
      {"reweight_tolerance", number(0, 1e3, [](Opt& o, double d) { o.reweightTolerance = d; })},
      {"reweight_window", number(0, 1e6, [](Opt& o, double d) { o.reweightHalfWindow_epochs = int(d); })},
      {"max_variance_factor", number(1, 1e6, [](Opt& o, double d) { o.maxVarianceFactor = d; })},
      {"min_code_variance_factor", number(1e-6, 1, [](Opt& o, double d) { o.minCodeVarianceFactor = d; })},
      {"postfit_sigma", number(0, 1e3, [](Opt& o, double d) { o.postfitSigmaFactor = d; })},
      {"reweight_doppler", flag([](Opt& o, bool b) { o.reweightDoppler = b; })},
      {"reweight_motion", flag([](Opt& o, bool b) { o.reweightMotion = b; })},
      {"max_motion_variance_factor", number(1, 1e6, [](Opt& o, double d) { o.maxMotionVarianceFactor = d; })},
      {"postfit_doppler", flag([](Opt& o, bool b) { o.postfitDoppler = b; })},
      {"max_split_passes", number(0, 100, [](Opt& o, double d) { o.maxSplitPasses = int(d); })},
      {"split_min_step", number(0, 1e3, [](Opt& o, double d) { o.splitMinStep_m = d; })},
      {"split_sigma", number(0, 1e3, [](Opt& o, double d) { o.splitSigmaFactor = d; })},
      {"ar", flag([](Opt& o, bool b) { o.ambiguityResolution = b; })},
      {"ratio", number(1, 1e3, [](Opt& o, double d) { o.ratioThreshold = d; })},
      {"ar_pair_constraints", flag([](Opt& o, bool b) { o.arPairConstraints = b; })},
      {"filter_fix_hypotheses", flag([](Opt& o, bool b) { o.testFilterFixes = b; })},
      {"filter_fix_max_offset", number(0, 0.5, [](Opt& o, double d) { o.filterFixMaxOffset_cyc = d; })},
      {"filter_fix_max_sigma", number(0, 10, [](Opt& o, double d) { o.filterFixMaxSigma_cyc = d; })},
      {"filter_fix_set_min_sats", number(0, 100, [](Opt& o, double d) { o.filterFixSetMinSatellites = int(d); })},
      {"filter_fix_set_p", number(0.5, 0.999999, [](Opt& o, double d) { o.filterFixSetProbability = d; })},
      {"ar_combination_constraints", flag([](Opt& o, bool b) { o.arCombinationConstraints = b; })},
      {"integer_constraint_sigma", number(1e-9, 1, [](Opt& o, double d) { o.integerConstraintSigma_cyc = d; })},
      {"min_success_rate", number(0, 1, [](Opt& o, double d) { o.minSuccessRate = d; })},
      {"max_candidate_sigma", number(0, 100, [](Opt& o, double d) { o.maxCandidateSigma_cyc = d; })},
      {"max_ambiguity_set", number(2, 1000, [](Opt& o, double d) { o.maxAmbiguitySet = int(d); })},
      {"ar_sets",
       [](Opt& o, const std::string& v, std::string& problem) {
         if (v == "epochs") o.arSets = graph::GssmOptions::ArSets::Epochs;
         else if (v == "chunks") o.arSets = graph::GssmOptions::ArSets::Chunks;
         else if (v == "windows") o.arSets = graph::GssmOptions::ArSets::Windows;
         else problem = "expected epochs, chunks or windows";
       }},
      {"ar_window", number(2, 1e7, [](Opt& o, double d) { o.arWindow_epochs = int(d); })},
      {"ar_small_window", number(0, 1e6, [](Opt& o, double d) { o.arSmallWindow_s = d; })},
      {"ar_partial",
       [](Opt& o, const std::string& v, std::string& problem) {
         if (v == "decorrelated") o.arPartial = graph::GssmOptions::ArPartial::Decorrelated;
         else if (v == "drop") o.arPartial = graph::GssmOptions::ArPartial::DropArcs;
         else problem = "expected decorrelated or drop";
       }},
      {"max_conditional_sigma", number(0, 1, [](Opt& o, double d) { o.maxConditionalSigma_cyc = d; })},
      {"ar_covariance_scale", number(1, 1e6, [](Opt& o, double d) { o.arCovarianceScale = d; })},
      {"ar_drop",
       [](Opt& o, const std::string& v, std::string& problem) {
         if (v == "variance") o.dropByVariance = true;
         else if (v == "misfit") o.dropByVariance = false;
         else problem = "expected variance or misfit";
       }},
      {"min_ambiguities", number(1, 1000, [](Opt& o, double d) { o.minAmbiguities = int(d); })},
      {"max_ar_rounds", number(0, 100, [](Opt& o, double d) { o.maxArRounds = int(d); })},
      {"min_fixed_dds", number(1, 100, [](Opt& o, double d) { o.minFixedDds = int(d); })},
      {"min_fixed_fraction", number(0, 1, [](Opt& o, double d) { o.minFixedDdFraction = d; })},
      {"max_fixed_sigma", number(0, 100, [](Opt& o, double d) { o.maxFixedPositionSigma_m = d; })},
      {"window_max_fixed_sigma", number(0, 100, [](Opt& o, double d) { o.windowMaxFixedPositionSigma_m = d; })},
      {"fixed_min_run", wholeNumber(1, 1000, [](Opt& o, double d) { o.fixedMinRun = int(d); })},
      {"fixed_residual_p", number(0, 0.999999, [](Opt& o, double d) { o.fixedResidualTestP = d; })},
      {"correlation_time", number(0, 3600, [](Opt& o, double d) { o.correlationTime_s = d; })},
      {"correlation_window", number(0, 86400, [](Opt& o, double d) { o.correlationHalfWindow_s = d; })},
      {"segment_epochs",  // 0 or >= 100: thousands of tiny graphs, each with its overlaps, would crawl
       [](Opt& o, const std::string& v, std::string& problem) {
         wholeNumber(0, 1e9, [](Opt& oo, double d) { oo.segmentEpochs = std::size_t(d); })(o, v, problem);
         if (problem.empty() && o.segmentEpochs > 0 && o.segmentEpochs < 100) problem = "expected 0 (one graph) or a whole number >= 100";
       }},
      {"segment_overlap", wholeNumber(0, 1e9, [](Opt& o, double d) { o.segmentOverlapEpochs = std::size_t(d); })},
      {"segment_threads", wholeNumber(1, 256, [](Opt& o, double d) { o.segmentThreads = int(d); })},
      {"window_jerk_h", number(0, 1e4, [](Opt& o, double d) { o.windowJerkSqrtPsdH = d; })},
      {"window_fixed_split_min_step", number(0, 1e3, [](Opt& o, double d) { o.windowFixedSplitMinStep_m = d; })},
      {"window_split_min_epochs_after", number(1, 1000, [](Opt& o, double d) { o.windowSplitMinEpochsAfter = int(d); })},
      {"window_jerk_v", number(0, 1e4, [](Opt& o, double d) { o.windowJerkSqrtPsdV = d; })},
      {"window_epochs", wholeNumber(3, 1e6, [](Opt& o, double d) { o.windowEpochs = int(d); })},
  };
  return s;
}

}  // namespace

graph::GssmOptions gssOptionsFromConfig(IniConfig& cfg) {
  graph::GssmOptions o;
  Table::read(cfg, "gss", setters(), o, "config/default.ini");
  return o;
}

const char* gssSettingsHelp() {
  return "  [gss] keys (--mode gss and gss-window; INI file or --set gss.KEY=VALUE; documented in config/default.ini):\n"
         "    cn0_deficit_weight code_ratio code_ratio_without_doppler code_ratio_redundant code_redundant_min_sats code_huber_k phase_huber_k filter_rejections filter_innovation_test filter_rejection_max_fraction readmit_sigma jerk_h jerk_v max_doppler_interval doppler_sigma doppler_curvature doppler_huber_k inter_system_phase inter_system_code inter_system_without_dds max_motion_gap prior_sigma moving_gap_min stationary_speed moving_gap_prior_sigma no_reverse_sigma no_reverse_reach no_reverse_min_code_dds max_iterations ordering\n"
         "    reweight_passes reweight_tolerance reweight_window max_variance_factor min_code_variance_factor postfit_sigma reweight_doppler postfit_doppler reweight_motion max_motion_variance_factor\n    max_split_passes split_min_step split_sigma ar ratio min_success_rate\n"
         "    max_candidate_sigma max_ambiguity_set ar_sets ar_window ar_small_window ar_partial max_conditional_sigma ar_covariance_scale ar_drop min_ambiguities max_ar_rounds min_fixed_dds min_fixed_fraction max_fixed_sigma fixed_residual_p fixed_min_run\n"
         "    correlation_time correlation_window segment_epochs segment_overlap segment_threads\n"
         "    ar_pair_constraints ar_combination_constraints integer_constraint_sigma filter_fix_hypotheses filter_fix_max_offset filter_fix_max_sigma filter_fix_set_min_sats filter_fix_set_p\n"
         "    window_epochs window_jerk_h window_jerk_v window_fixed_split_min_step window_split_min_epochs_after window_max_fixed_sigma (--mode gss-window)\n";
}

}  // namespace gss::app
