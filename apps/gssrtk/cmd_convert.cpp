// gssrtk convert: RINEX -> rawlog (rover + base + navigation, one self-contained file), rawlog ->
// RINEX 3.04, and RINEX <-> compact RINEX. The conversions themselves live in gss_obs / gss_gnss;
// this file only parses the command line and maps errors to exit codes.
#include "cmd_convert.h"

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "cli_args.h"
#include "gss/gnss/error.h"
#include "gss/gnss/hatanaka.h"
#include "obs_plugin.h"

namespace gss::app {

namespace {

struct ConvertArgs {
  bool help = false;
  std::string rover, base, out, rawlog, to, in, outDir;
  std::vector<std::string> nav;
};

ConvertArgs parseConvertArgs(int argc, char** argv) {
  ConvertArgs a;
  const std::map<std::string, std::string*> single = {{"--rover", &a.rover}, {"--base", &a.base},     {"--out", &a.out},
                                                     {"--rawlog", &a.rawlog}, {"--to", &a.to},       {"--in", &a.in},
                                                     {"--out-dir", &a.outDir}};
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i], value;
    if (arg == "--help" || arg == "-h") {
      a.help = true;
      continue;
    }
    const auto eq = arg.find('=');
    const bool inlineValue = arg.rfind("--", 0) == 0 && eq != std::string::npos;
    if (inlineValue) value = arg.substr(eq + 1), arg = arg.substr(0, eq);
    const bool isNav = arg == "--nav";
    const auto it = single.find(arg);
    if (!isNav && it == single.end()) throw UsageError("unknown option '" + arg + "'");
    if (!inlineValue) {
      if (i + 1 >= argc) throw UsageError(arg + " needs a value");
      value = argv[++i];
    }
    if (value.empty()) throw UsageError(arg + " needs a non-empty value");
    if (isNav) {
      a.nav.push_back(value);
      while (i + 1 < argc && argv[i + 1][0] != '-') a.nav.push_back(argv[++i]);  // --nav A B C
    } else {
      if (!it->second->empty()) throw UsageError(arg + " given twice");
      *it->second = value;
    }
  }
  return a;
}

void require(bool ok, const char* message) {
  if (!ok) throw UsageError(message);
}

int rinexToRawlog(const ConvertArgs& a) {
  require(!a.out.empty(), "--out X.rawlog is required with --rover");
  require(a.rawlog.empty() && a.in.empty() && a.outDir.empty() && (a.to.empty() || a.to == "rawlog"),
          "--rover converts RINEX to a rawlog: --rawlog, --in, --out-dir and --to (other than rawlog) do not apply");
  const auto s = rawlogPlugin().rinexToRawlog(a.rover, a.base, a.nav, a.out);
  std::printf("%s: %zu objects: %zu rover epochs, %zu base epochs, %zu Kepler + %zu GLONASS ephemerides\n", a.out.c_str(),
              s.objects, s.roverEpochs, s.baseEpochs, s.keplerEphemerides, s.glonassEphemerides);
  if (!s.warnings.empty()) std::fprintf(stderr, "warnings:\n%s", s.warnings.c_str());
  return kExitOk;
}

int rawlogToRinex(const ConvertArgs& a) {
  require(a.to == "rinex", "--rawlog needs --to rinex");
  require(!a.outDir.empty(), "--rawlog needs --out-dir D");
  require(a.nav.empty() && a.base.empty() && a.in.empty() && a.out.empty(),
          "--rawlog converts to RINEX files in --out-dir: --nav, --base, --in and --out do not apply");
  obs::ConvertSummary s;
  const auto paths = rawlogPlugin().rawlogToRinex(a.rawlog, a.outDir, &s);
  for (const auto& p : paths) std::printf("wrote %s\n", p.c_str());
  std::printf("%zu objects read: %zu rover epochs, %zu base epochs (navigation data is not written back)\n", s.objects,
              s.roverEpochs, s.baseEpochs);
  if (s.valuesDropped) std::fprintf(stderr, "warning: %zu values could not be written in RINEX\n", s.valuesDropped);
  if (paths.empty()) std::fprintf(stderr, "warning: the rawlog holds no GNSS epoch; nothing written\n");
  return kExitOk;
}

int hatanaka(const ConvertArgs& a) {
  require(!a.in.empty() && !a.out.empty(), "--to crx|rinex with --in needs --out");
  require(a.rover.empty() && a.base.empty() && a.nav.empty() && a.rawlog.empty() && a.outDir.empty(),
          "--in/--out convert one file: --rover, --base, --nav, --rawlog and --out-dir do not apply");
  if (a.to == "crx") gnss::compressRinexFile(a.in, a.out);
  else if (a.to == "rinex") gnss::decompressCrxFile(a.in, a.out);
  else throw UsageError("--to must be crx or rinex with --in");
  std::printf("wrote %s\n", a.out.c_str());
  return kExitOk;
}

}  // namespace

void printConvertHelp() {
  std::printf(
      "usage: gssrtk convert --rover R.obs [--base B.obs] [--nav N...] --out X.rawlog\n"
      "       gssrtk convert --rawlog X.rawlog --to rinex --out-dir D\n"
      "       gssrtk convert --to crx --in FILE.obs --out FILE.crx\n"
      "       gssrtk convert --to rinex --in FILE.crx --out FILE.obs\n"
      "\n"
      "RINEX observation files (2.x/3.x/4.x, plain, gzip or Hatanaka) and navigation files become one\n"
      "self-contained MRPT rawlog (observations-only format, gzip): header objects, the navigation data,\n"
      "then the rover ('ROVER') and base ('BASE') epochs in time order. Open it with\n"
      "  rawlog-edit -p libgss_obs.so --info -i X.rawlog      RawLogViewer -l libgss_obs.so X.rawlog\n"
      "--to rinex writes D/rover.obs and D/base.obs (RINEX 3.04) back from a rawlog.\n"
      "--nav may be repeated or followed by several files. Outputs are written to a temporary name\n"
      "and renamed when complete.\n"
      "\n"
      "Exit codes: 0 ok, 2 usage error, 3 input error (file:line: problem), 1 output not writable.\n"
      "\n"
      "Examples:\n"
      "  gssrtk convert --rover SEPT265G.21O --base 3034265G.21O --nav SEPT2650.21P --out drive.rawlog\n"
      "  gssrtk convert --rawlog drive.rawlog --to rinex --out-dir back/\n"
      "  gssrtk convert --to crx --in SEPT265G.21O --out SEPT265G.21D\n"
      "  gssrtk convert --to rinex --in SEPT265G.21D --out SEPT265G.21O\n");
}

int runConvertCommand(int argc, char** argv) {
  try {
    const ConvertArgs a = parseConvertArgs(argc, argv);
    if (a.help) {
      printConvertHelp();
      return kExitOk;
    }
    if (!a.rover.empty()) return rinexToRawlog(a);
    if (!a.rawlog.empty()) return rawlogToRinex(a);
    if (!a.in.empty()) return hatanaka(a);
    require(a.base.empty(), "--base needs --rover");
    throw UsageError("nothing to convert: give --rover, --rawlog or --in (see gssrtk convert --help)");
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gssrtk convert: %s\n", e.what());
    return kExitUsage;
  } catch (const gnss::InputError& e) {
    std::fprintf(stderr, "gssrtk convert: %s\n", e.what());
    return kExitInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gssrtk convert: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace gss::app
