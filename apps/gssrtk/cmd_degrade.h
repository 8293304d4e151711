#pragma once
/** @file cmd_degrade.h
 *  `gssrtk degrade`: makes a real rover recording hard (the degrader of `gssrtk simulate --degrade`,
 *  same implementation) and writes, beside the degraded RINEX, faults.csv (one line per injected
 *  fault) and faults.json (a manifest: inputs, settings, seed, statistics, counts and every fault). */
#include <cstdint>
#include <string>
#include <vector>

#include "gss/sim/degrader.h"
#include "gss/sim/scenario_config.h"

namespace gss::app {

/** Arguments after "degrade". Exit codes: 0 ok, 2 usage, 3 input error, 1 output error. */
int runDegradeCommand(const std::vector<std::string>& args);
void printDegradeHelp();

/** What one degradation read and produced: the content of faults.json besides the fault list. */
struct DegradeManifest {
  std::string roverIn, roverOut, truthCsv, scenario, faultsCsv;
  std::vector<std::string> nav;
  uint64_t seed = 0;
  sim::DegraderStats stats;
};

/** Writes faults.json: the manifest, the degrader settings actually read from `cfg` (sorted by key)
 *  and the faults re-read from manifest.faultsCsv. Deterministic: same inputs, same bytes.
 *  Throws std::runtime_error when the file cannot be written. */
void writeDegradeManifest(const std::string& jsonPath, const DegradeManifest& manifest,
                          const sim::ScenarioConfig& cfg);

}  // namespace gss::app
