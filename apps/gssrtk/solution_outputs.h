#pragma once
/** @file solution_outputs.h
 *  The outputs of `gssrtk solve`: every --out of the command line opened as one
 *  gss::io::SolutionOutputSet (the rawlog and pose3d formats through the MRPT plugin), so that all
 *  of them are written from the same records and committed together. */
#include <optional>
#include <string>

#include <Eigen/Core>

#include "cli_args.h"
#include "gss/io/solution_output_set.h"

namespace gss::app {

/** Opens the outputs of `a` with header `meta`. The origin of the local-frame outputs (CSV, TUM,
 *  pose3d): --origin, else `basePosition_m` ("base position"), else the first solution. Throws
 *  gnss::InputError when a file cannot be created or the MRPT plugin cannot be loaded. */
io::SolutionOutputSet openSolutionOutputs(const SolveArgs& a, io::SolutionMeta meta,
                                          const std::optional<Eigen::Vector3d>& basePosition_m);

/** "a.pos, b.kml": the output files, for messages. */
std::string outputList(const SolveArgs& a);

}  // namespace gss::app
