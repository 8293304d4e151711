#include "cli_args.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>

#include "gss/gnss/constants.h"
#include "gss/gnss/geodesy.h"
#include "gss/gnss/satellite.h"

namespace gss::app {

double parseNumber(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw UsageError(what + ": not a number: '" + text + "'");
  return v;
}

Eigen::Vector3d parseTriple(const std::string& text, const std::string& what) {
  Eigen::Vector3d v;
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = text.find(',', start);
    if ((i < 2) == (comma == std::string::npos)) throw UsageError(what + ": expected three comma-separated numbers");
    v[i] = parseNumber(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start), what);
    start = comma + 1;
  }
  return v;
}

const std::vector<std::string>& knownSolveModes() {
  static const std::vector<std::string> modes = {"spp", "forward", "backward", "fbkf", "gss", "gss-window"};
  return modes;
}

namespace {

using Handler = std::function<void(SolveArgs&, const std::string&)>;

/** `--out FILE`: the format is the pending --format, else the file name's (solution_format.h). */
void addOutput(SolveArgs& a, const std::string& path) {
  if (path.empty()) throw UsageError("--out: empty file name");
  OutputSpec o;
  o.path = path;
  if (a.pendingFormat) {
    o.format = *a.pendingFormat;
    o.formatGiven = true;
    a.pendingFormat.reset();
  } else if (const auto f = io::solutionFormatFromPath(path)) {
    o.format = *f;
  } else {
    throw UsageError("--out " + path + ": cannot tell the format from the name; give --format NAME before it (" +
                     io::solutionFormatNames() + ")");
  }
  for (const OutputSpec& other : a.outputs)
    if (other.path == path) throw UsageError("--out " + path + " is given twice");
  a.outputs.push_back(o);
  if (a.out.empty()) a.out = path;
}

const std::map<std::string, Handler>& valueOptions() {
  static const std::map<std::string, Handler> opts = {
      {"--rover", [](SolveArgs& a, const std::string& v) { a.rover = v; }},
      {"--base", [](SolveArgs& a, const std::string& v) { a.base = v; }},
      {"--rawlog", [](SolveArgs& a, const std::string& v) { a.rawlog = v; }},
      {"--nav", [](SolveArgs& a, const std::string& v) { a.nav.push_back(v); }},
      {"--out", [](SolveArgs& a, const std::string& v) { addOutput(a, v); }},
      {"--format",
       [](SolveArgs& a, const std::string& v) {
         if (a.pendingFormat) throw UsageError("--format " + v + ": the previous --format has no --out after it");
         const auto f = io::solutionFormatFromName(v);
         if (!f) throw UsageError("--format: unknown format '" + v + "' (" + io::solutionFormatNames() + ")");
         a.pendingFormat = f;
       }},
      {"--origin",
       [](SolveArgs& a, const std::string& v) {
         const Eigen::Vector3d llh = parseTriple(v, "--origin");
         if (std::fabs(llh[0]) > 90.0 || std::fabs(llh[1]) > 360.0 || std::fabs(llh[2]) > 1e5)
           throw UsageError("--origin: expected LAT,LON in degrees and height in metres");
         a.origin_m = gnss::geodeticToEcef({llh[0] * gnss::kDegToRad, llh[1] * gnss::kDegToRad, llh[2]});
       }},
      {"--mode",
       [](SolveArgs& a, const std::string& v) {
         a.mode = v;
         a.modeGiven = true;
       }},
      {"--config", [](SolveArgs& a, const std::string& v) { a.config = v; }},
      {"--set", [](SolveArgs& a, const std::string& v) { a.sets.push_back(v); }},
      {"--sat-status", [](SolveArgs& a, const std::string& v) { a.satStatus = v; }},
      {"--systems",
       [](SolveArgs& a, const std::string& v) {
         gnss::SystemMask m = 0;
         if (!gnss::parseSystemMask(v, m) || m == 0) throw UsageError("--systems: expected letters of G,R,E,C,J: '" + v + "'");
         a.systems = v;
       }},
      {"--freqs",
       [](SolveArgs& a, const std::string& v) {
         const double f = parseNumber(v, "--freqs");
         if (f != 1 && f != 2 && f != 3) throw UsageError("--freqs: expected 1, 2 or 3");
         a.freqs = int(f);
       }},
      {"--elmask",
       [](SolveArgs& a, const std::string& v) {
         const double e = parseNumber(v, "--elmask");
         if (e < 0.0 || e >= 90.0) throw UsageError("--elmask: expected degrees in [0, 90)");
         a.elmask_deg = e;
       }},
      {"--armode",
       [](SolveArgs& a, const std::string& v) {
         if (v != "off" && v != "continuous" && v != "instantaneous" && v != "fix-and-hold")
           throw UsageError("--armode: expected off, continuous, instantaneous or fix-and-hold");
         a.armode = v;
       }},
      {"--window",
       [](SolveArgs& a, const std::string& v) {
         const double n = parseNumber(v, "--window");
         if (n != std::floor(n) || n < 3 || n > 1e6)
           throw UsageError("--window: expected a whole number of epochs >= 3, got '" + v + "'");
         a.window = int(n);
       }},
      {"--ratio",
       [](SolveArgs& a, const std::string& v) {
         const double r = parseNumber(v, "--ratio");
         if (r < 1.0) throw UsageError("--ratio: expected a value >= 1");
         a.ratio = r;
       }},
      {"--base-pos",
       [](SolveArgs& a, const std::string& v) {
         if (a.basePosition_m) throw UsageError("give only one of --base-pos and --base-llh");
         const Eigen::Vector3d p = parseTriple(v, "--base-pos");
         if (p.norm() < 6.0e6 || p.norm() > 7.0e6) throw UsageError("--base-pos: not an ECEF position near the Earth's surface");
         a.basePosition_m = p;
       }},
      {"--base-llh",
       [](SolveArgs& a, const std::string& v) {
         if (a.basePosition_m) throw UsageError("give only one of --base-pos and --base-llh");
         const Eigen::Vector3d llh = parseTriple(v, "--base-llh");
         if (std::fabs(llh[0]) > 90.0 || std::fabs(llh[1]) > 360.0 || std::fabs(llh[2]) > 1e5)
           throw UsageError("--base-llh: expected LAT,LON in degrees and height in metres");
         a.basePosition_m = gnss::geodeticToEcef({llh[0] * gnss::kDegToRad, llh[1] * gnss::kDegToRad, llh[2]});
       }},
  };
  return opts;
}

void checkRequired(const SolveArgs& a) {
  if (!a.rawlog.empty()) {
    if (!a.rover.empty() || !a.base.empty())
      throw UsageError("--rawlog holds the rover and the base: do not give --rover or --base with it");
  } else {
    if (a.rover.empty()) throw UsageError("missing --rover FILE (or --rawlog FILE)");
    if (a.nav.empty()) throw UsageError("missing --nav FILE");
  }
  if (a.out.empty()) throw UsageError("missing --out FILE");
  if (a.pendingFormat)
    throw UsageError(std::string("--format ") + io::toString(*a.pendingFormat) +
                     " applies to the --out after it, and none follows");
  const auto& modes = knownSolveModes();
  if (std::find(modes.begin(), modes.end(), a.mode) == modes.end())
    throw UsageError("unknown --mode '" + a.mode + "' (spp, forward, backward, fbkf, gss, gss-window)");
  if (a.window && a.mode != "gss-window") throw UsageError("--window is an option of --mode gss-window");
}

}  // namespace

SolveArgs parseSolveArgs(const std::vector<std::string>& args) {
  SolveArgs a;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string name = args[i], value;
    if (name == "--help" || name == "-h") {
      a.help = true;
      continue;
    }
    if (name == "--quiet" || name == "-q") {
      a.quiet = true;
      continue;
    }
    const std::size_t eq = name.find('=');
    const bool inlineValue = name.rfind("--", 0) == 0 && eq != std::string::npos;
    if (inlineValue) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const auto it = valueOptions().find(name);
    if (it == valueOptions().end()) throw UsageError("unknown option '" + args[i] + "'");
    if (!inlineValue) {
      if (i + 1 >= args.size()) throw UsageError(name + ": missing value");
      value = args[++i];
    }
    it->second(a, value);
  }
  if (!a.help) checkRequired(a);
  return a;
}

bool OptionReader::next() {
  if (next_ >= args_.size()) return false;
  name_ = args_[next_++];
  const std::size_t eq = name_.find('=');
  hasInlineValue_ = name_.rfind("--", 0) == 0 && eq != std::string::npos;
  if (hasInlineValue_) {
    inlineValue_ = name_.substr(eq + 1);
    name_.resize(eq);
  }
  return true;
}

std::string OptionReader::value() {
  if (hasInlineValue_) return inlineValue_;
  if (next_ >= args_.size()) throw UsageError("option " + name_ + " needs a value");
  return args_[next_++];
}

std::vector<std::string> OptionReader::valueAndFollowing() {
  const bool inlineGiven = hasInlineValue_;
  std::vector<std::string> values{value()};
  while (!inlineGiven && next_ < args_.size() && args_[next_].rfind("--", 0) != 0) values.push_back(args_[next_++]);
  return values;
}

}  // namespace gss::app
