#pragma once
/** @file cli_args.h
 *  Command-line parsing of `gssrtk solve`. Options take their value as the next argument or after
 *  '=' (`--elmask 15` or `--elmask=15`). Errors throw UsageError (exit code 2). */
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gss/io/solution_format.h"

namespace gss::app {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** Walks the options of a subcommand, "--name value" or "--name=value":
 *    for (OptionReader opt(args); opt.next();) { if (opt.name() == "--out") a.out = opt.value(); ... }
 *  value() throws UsageError("option --name needs a value") when the value is missing. */
class OptionReader {
 public:
  explicit OptionReader(const std::vector<std::string>& args) : args_(args) {}
  /** Moves to the next argument; false after the last one. */
  bool next();
  /** The argument, without an "=value" part. */
  const std::string& name() const { return name_; }
  /** The value given after '=' or, else, the next argument (consumed). */
  std::string value();
  /** Also consumes the following arguments that do not start with "--" (e.g. "--nav A B C"),
   *  unless the value was given after '='. */
  std::vector<std::string> valueAndFollowing();

 private:
  const std::vector<std::string>& args_;
  std::size_t next_ = 0;
  std::string name_, inlineValue_;
  bool hasInlineValue_ = false;
};

/** Exit codes of every subcommand. */
enum ExitCode : int { kExitOk = 0, kExitUsage = 2, kExitInput = 3, kExitNoSolution = 4 };

/** One `--out FILE` of `gssrtk solve`: the file and its format, from the `--format` given just
 *  before it or else from the file name (gss/io/solution_format.h). */
struct OutputSpec {
  std::string path;
  io::SolutionFormat format = io::SolutionFormat::PosXyz;
  bool formatGiven = false;  ///< by --format rather than by the extension
};

struct SolveArgs {
  bool help = false;
  std::string rover, base, out, config, satStatus;
  std::string rawlog;  ///< --rawlog: rover, base and navigation from one GNSS rawlog instead of RINEX
  std::vector<std::string> nav;
  std::string mode = "spp";
  bool quiet = false;      ///< --quiet: no progress, notes or summary on stderr (errors only)
  bool modeGiven = false;  ///< --mode was on the command line (it then wins over an RTKLIB .conf)
  std::optional<Eigen::Vector3d> basePosition_m;  ///< from --base-pos or --base-llh (converted to ECEF)
  std::vector<std::string> sets;                  ///< "section.key=value", in command-line order
  std::optional<std::string> systems;             ///< "G,R,E,C,J"
  std::optional<int> freqs;
  std::optional<double> elmask_deg, ratio;
  std::optional<int> window;  ///< --window N: epochs of the gss-window graph (>= 3)
  std::optional<std::string> armode;  ///< off|continuous|instantaneous|fix-and-hold
  std::vector<OutputSpec> outputs;    ///< every --out in command-line order; `out` is the first one's path
  std::optional<Eigen::Vector3d> origin_m;  ///< --origin LAT,LON,H as ECEF: origin of the ENU outputs
  std::optional<io::SolutionFormat> pendingFormat;  ///< parser state: a --format waiting for its --out
};

/** Parses the arguments after "solve". Checks presence of the required options unless --help. */
SolveArgs parseSolveArgs(const std::vector<std::string>& args);

/** The modes `--mode` accepts (all implemented). */
const std::vector<std::string>& knownSolveModes();

/** Strict number parsing: the whole text must be a finite number. */
double parseNumber(const std::string& text, const std::string& what);
/** "X,Y,Z" (three numbers). */
Eigen::Vector3d parseTriple(const std::string& text, const std::string& what);

}  // namespace gss::app
