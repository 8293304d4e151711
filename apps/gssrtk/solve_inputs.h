#pragma once
/** @file solve_inputs.h
 *  What `gssrtk solve` reads, from RINEX files (--rover, --base, --nav) or from one rawlog
 *  (--rawlog, plus optional extra --nav files): the rover and base epoch sources and the
 *  navigation data. The estimators see only gnss::EpochSource, not the file format. */
#include <memory>
#include <string>
#include <vector>

#include "cli_args.h"
#include "gss/gnss/ephemeris.h"
#include "gss/gnss/epoch_source.h"

namespace gss::app {

struct SolveInputs {
  std::unique_ptr<gnss::EpochSource> rover;
  std::unique_ptr<gnss::EpochSource> base;  ///< nullptr unless the mode uses a base
  gnss::NavigationData nav;                  ///< the rawlog's, then every --nav file appended
  std::vector<std::string> inputFiles;       ///< for the .pos header: observation files, then --nav files
  std::string navigationName;                ///< names the navigation input in error messages
};

/** Opens the inputs of `a`. With `useBase` the base is opened (RINEX: --base, which the caller
 *  has checked is given; rawlog: its BASE station, InputError if it has none); without it a RINEX
 *  --base is only validated and a rawlog's BASE station is not read. Throws gnss::InputError. */
SolveInputs openSolveInputs(const SolveArgs& a, bool useBase);

}  // namespace gss::app
