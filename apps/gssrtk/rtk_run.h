#pragma once
/** @file rtk_run.h
 *  `gssrtk solve --mode forward|backward|fbkf`: relative positioning with the RTK Kalman filter. */
#include "cli_args.h"
#include "ini_config.h"

namespace gss::app {

int runRtk(const SolveArgs& a, IniConfig& cfg);

}  // namespace gss::app
