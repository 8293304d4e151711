#pragma once
/** @file scenario_runner.h
 *  Runs one simulation scenario described by a ScenarioConfig (the keys are documented in
 *  the preset INI files under config/scenarios and doc/simulator.md) and writes, into an output folder:
 *  rover.obs, base.obs (RINEX 3.04), the navigation files used (nav.rnx for the nominal
 *  constellation, else copies of the given files), truth.csv (`gps_week,tow_s,x,y,z`),
 *  base.xyz, faults.csv (injected faults, for evaluation only), rnx2rtkp.conf (systems and
 *  atmosphere options for Debian's rnx2rtkp) and summary.txt. Epochs stream to the writers: memory
 *  does not grow with the duration. */
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "gss/sim/scenario_config.h"

namespace gss::sim {

struct ScenarioSummary {
  std::string name;
  std::size_t epochs = 0, roverEpochs = 0;
  double medianTracked = 0, medianTrackedAbove15 = 0;  ///< rover satellites per epoch
  double medianTrackedInCanyon = 0;                    ///< rover satellites per canyon epoch
  double canyonFraction = 0;                           ///< share of rover epochs in a canyon
  std::size_t slips = 0, lockLosses = 0, outliers = 0, outages = 0, canyonWindows = 0;
  std::string roverObs, baseObs, truthCsv, faultsCsv, rtklibConf;
  std::vector<std::string> navFiles;
  double baseEcef_m[3] = {0, 0, 0};
  /** summary.txt contents. */
  std::string text() const;
};

/** Progress callback: fraction done in [0, 1]. */
using ProgressFn = std::function<void(double)>;

/** Runs the scenario; throws gnss::InputError for bad settings or input files and
 *  std::runtime_error for output errors. Unused keys are reported through `unusedKeys`. */
ScenarioSummary runScenario(const ScenarioConfig& cfg, const std::string& outDir, const ProgressFn& progress = {});

}  // namespace gss::sim
