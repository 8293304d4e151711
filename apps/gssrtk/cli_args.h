#pragma once
/** @file cli_args.h
 *  Command-line parsing of `gssrtk solve`. Options take their value as the next argument or after
 *  '=' (`--elmask 15` or `--elmask=15`). Errors throw UsageError (exit code 2). */
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace gss::app {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** Exit codes of every subcommand. */
enum ExitCode : int { kExitOk = 0, kExitUsage = 2, kExitInput = 3, kExitNoSolution = 4 };

struct SolveArgs {
  bool help = false;
  std::string rover, base, out, config, satStatus;
  std::string rawlog;  ///< --rawlog: rover, base and navigation from one GNSS rawlog instead of RINEX
  std::vector<std::string> nav;
  std::string mode = "spp";
  std::optional<Eigen::Vector3d> basePosition_m;  ///< from --base-pos or --base-llh (converted to ECEF)
  std::vector<std::string> sets;                  ///< "section.key=value", in command-line order
  std::optional<std::string> systems;             ///< "G,R,E,C,J"
  std::optional<int> freqs;
  std::optional<double> elmask_deg, ratio;
  std::optional<std::string> armode;  ///< off|continuous|instantaneous|fix-and-hold
};

/** Parses the arguments after "solve". Checks presence of the required options unless --help. */
SolveArgs parseSolveArgs(const std::vector<std::string>& args);

/** The modes `--mode` accepts (spp, forward, backward, fbkf are implemented). */
const std::vector<std::string>& knownSolveModes();

/** Strict number parsing: the whole text must be a finite number. */
double parseNumber(const std::string& text, const std::string& what);
/** "X,Y,Z" (three numbers). */
Eigen::Vector3d parseTriple(const std::string& text, const std::string& what);

}  // namespace gss::app
